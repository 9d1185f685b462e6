"""The block stiffness assembled once plus the contact terms (continuum/fe/assembly.py) against
the full Jacobian form's assembly, matrix entry by entry, on a small sliding Hertz mesh.

The two are the same sums of the same element integrals, split into the volume and the
contact-surface part, so they agree to round-off: the tolerance 1e-12 of the largest entry
(entries are sums of ~30 element contributions of alternating sign; double precision
gives ~1e-15 each). The state is a slid one (contact, pressure-switched friction and
slip on), so every term of both phases' Jacobians is exercised.
"""
import numpy as np
from fe_cases import hertz_scene, load_mesh

from continuum.studies.fe import resolve_slide

F = 1e-3


def _dense(A):
    return A.convert("dense").getDenseArray().copy()


def test_block_plus_contact_equals_the_full_assembly(tmp_path):
    from continuum.fe import compat
    from continuum.fe.assembly import BlockJacobian
    from continuum.fe.model import FeModel
    sc = resolve_slide(hertz_scene(dict(element_order=1, sliding="yes"),
                                   coating=dict(mu_low=0.1, mu_high=0.4, p_crit=1e8)).replace({
        "load.normal_load": (F,), "mesh.flat_size": 1.0, "mesh.growth": 0.5,
        "mesh.block_width": 20.0, "mesh.block_depth": 20.0, "mesh.far_size": 0.3}))
    mesh, ft, summary = load_mesh(sc, tmp_path / "m")
    model = FeModel(sc, mesh, ft, summary)
    pb = model.pb
    # a contact state: the slider pressed in, the block displaced by a smooth field, slid
    d = 2.0 * float(model.approach_estimate(F))
    pb.slider.approach.value = d
    pb.u.interpolate(lambda x: np.vstack([0.1 * d * np.sin(x[1] / x[1].ptp()), 0.05 * d * x[0] / x[0].ptp(),
                                          -0.3 * d * np.exp(-(x[0] ** 2 + x[1] ** 2) / (x[0].ptp() / 4) ** 2)]))
    pb.u.x.scatter_forward()
    pb.eps_slip.value = 1e-3 * d
    pb.slider.offset.value = 0.2 * d
    for full_form, contact_form in ((pb.jacobian_normal, pb.contact_jacobian_normal),
                                    (pb.jacobian_slide, pb.contact_jacobian_slide)):
        problem = compat.nonlinear_problem(pb.residual_slide, pb.u, pb.bcs, full_form, {})
        a_full = compat.create_matrix(problem.a)
        problem.J(compat.petsc_vec_of(pb.u), a_full)
        block = BlockJacobian(pb.block_stiffness, problem.a, pb.bcs)
        jac = block.phase(contact_form)
        a_split = jac.matrix()
        jac.assemble(a_split)
        full, split = _dense(a_full), _dense(a_split)
        contact = _dense(a_split) - _dense(block.K)
        scale = np.abs(full).max()
        print("split - full", np.abs(split - full).max() / scale, "contact", np.abs(contact).max() / scale)
        assert np.abs(contact).max() > 1e-3 * scale        # the contact terms are there
        assert np.abs(split - full).max() <= 1e-12 * scale
        # the Dirichlet rows keep their unit diagonal (not doubled by the contact assembly)
        rows = np.flatnonzero(np.all(full - np.diag(np.diag(full)) == 0.0, axis=1))
        assert len(rows) > 0 and np.all(np.diag(split)[rows] == 1.0)
        for m in (a_full, a_split):
            m.destroy()
        block.destroy()
    model.destroy()
