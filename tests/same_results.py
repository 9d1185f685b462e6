"""One check for the tests that ask two solvers for the same results bit for bit (a sites
file or a grading against the plain lattice): every summary number but the wall time and
every contact array of each load point equal."""
import numpy as np


def assert_same_points(a, b, loads):
    """solve(f) of the solvers ``a`` and ``b`` at each load f [N]: summaries (but wall_time)
    and contact arrays bitwise equal."""
    for f in loads:
        ra, rb = a.solve(f), b.solve(f)
        sa, sb = ra.summary(), rb.summary()
        assert {k: v for k, v in sa.items() if k != "wall_time"} == {k: v for k, v in sb.items() if k != "wall_time"}
        for k in ra.contacts:
            np.testing.assert_array_equal(ra.contacts[k], rb.contacts[k], err_msg=k)
