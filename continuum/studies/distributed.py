"""Where a study's independent tasks run: here, one after another (the default), or on Dask.

A study (``superlub dem``, ``fe``, ``compare``, ``refine``, ``design``) hands its tasks to
an Engine; a task is one scene variant (one combination of ``[sweep]``, one design-map
cell), whose loads share a warm-started solver or a mesh and so run in order in one
process, exactly as the serial loop runs them. The task writes every point it finishes
into the study's per-point cache (continuum.results.PointCache, atomic files), which stays
the single source of truth: the study's process assembles results.json from the task
results in the serial order, so a distributed run writes the serial run's results.json
apart from wall times and the ``engine`` entry, and a study interrupted anywhere (a
worker killed, the scheduler or the study's process stopped) resumes from the cache
without recomputing a finished point.

    Engine()                          serial, in this process (results and output unchanged)
    Engine(workers=2)                 a dask.distributed LocalCluster of 2 worker processes
    Engine(scheduler="tcp://h:8786")  the workers of a running scheduler (a batch job's:
                                      docs/design.md has the SLURM recipe)

Workers are processes by default (dolfinx and PETSc are not thread-safe; numba and the
GIL would serialise threads); ``processes=False`` (threads) is for fast tests of the
reductions only. ``ranks > 1`` runs each task under ``mpirun -n ranks`` (run_under_mpi), so
a continuum point keeps its own MPI ranks. Workers need the study's output directory on a
filesystem they share with it.
"""
from __future__ import annotations

import argparse
import collections
import contextlib
import os
import pickle
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dem_ref.errors import InputError

if TYPE_CHECKING:
    from distributed import Client, LocalCluster


class Engine:
    """Runs a study's tasks serially or on Dask (module doc)."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None, processes: bool = True,
                 ranks: int = 1, progress: bool = True) -> None:
        if workers is not None and workers < 1:
            raise InputError(f"--workers {workers}: must be >= 1")
        if workers is not None and scheduler is not None:
            raise InputError("--workers and --scheduler: give one (a local cluster of N workers, "
                             "or the address of a running scheduler)")
        if ranks < 1:
            raise InputError(f"--ranks {ranks}: must be >= 1")
        self.workers, self.scheduler, self.processes = workers, scheduler, processes
        self.ranks, self.progress = ranks, progress
        self._client: Client | None = None
        self._cluster: LocalCluster | None = None

    @property
    def distributed(self) -> bool:
        return self.workers is not None or self.scheduler is not None

    @property
    def task_lines(self) -> bool:
        """Whether a task's own progress lines reach this terminal unmixed: serial, or a
        local cluster of one worker (its stderr is this one's; under --ranks the mpirun
        child's lines are passed on as they come)."""
        return not self.distributed or (self.scheduler is None and self.workers == 1)

    def describe(self) -> dict[str, Any]:
        """The ``engine`` entry of results.json (not part of any point's record): for a
        running scheduler, ``processes`` says what its workers are (asked of them)."""
        if not self.distributed:
            return {"kind": "serial"}
        processes = self.processes if self.scheduler is None else _workers_in_processes(self.client())
        return {"kind": "dask", "workers": self.workers, "scheduler": self.scheduler,
                "processes": processes, "ranks": self.ranks}

    # --- running tasks ---------------------------------------------------------------
    def map(self, fn: Callable[..., Any], tasks: Iterable[Sequence[Any]],
            on_result: Callable[[int, Any], object] | None = None, label: str = "task",
            points: Sequence[int] | None = None) -> list[Any]:
        """Run ``fn(*task)`` for every task; returns the results in the tasks' order (each
        task's arguments and result are fn's own: Any).

        ``on_result(index, result)`` is called in this process as each task finishes (in
        order when serial, as they complete on Dask). ``points[i]``: the points task i
        holds, for the progress lines (default 1 each).
        """
        tasks = list(tasks)
        out: list[Any] = [None] * len(tasks)
        one = study_threads(len(tasks))
        if not self.distributed or not tasks:
            for i, task in enumerate(tasks):
                out[i] = _run_task(fn, task, self.ranks, one)
                if on_result is not None:
                    on_result(i, out[i])
            return out
        from distributed import as_completed
        client = self.client()
        threads = one or _numba_threads(client)
        tag = os.urandom(4).hex()
        futures = {client.submit(_run_task, fn, task, self.ranks, threads, pure=False,
                                 key=f"{label}-{tag}-{i}"): i
                   for i, task in enumerate(tasks)}
        weight = list(points) if points is not None else [1] * len(tasks)
        index = {f.key: i for f, i in futures.items()}
        total, done, t0 = sum(weight), 0, time.perf_counter()
        for fut in as_completed(futures):
            i = futures[fut]
            out[i] = fut.result()
            done += weight[i]
            if on_result is not None:
                on_result(i, out[i])
            if self.progress:
                running = sum(weight[index[k]] for k in _busy(client) if k in index and out[index[k]] is None)
                print(f"[dask] points done {done}, running {running}, left {total - done - running} "
                      f"({time.perf_counter() - t0:.1f} s)", file=sys.stderr, flush=True)
        return out

    # --- the Dask client ---------------------------------------------------------------
    def client(self) -> Client:
        """The dask.distributed Client: a LocalCluster started on first use, or the scheduler."""
        if self._client is not None:
            return self._client
        try:
            from distributed import Client, LocalCluster
        except ImportError:                       # pragma: no cover - a broken install
            raise InputError("--workers/--scheduler need dask.distributed; reinstall superlub "
                             "(make test installs it)") from None
        if self.scheduler is not None:
            try:
                self._client = Client(self.scheduler, timeout="20s")
            except OSError as exc:
                raise InputError(f"--scheduler {self.scheduler}: cannot connect ({exc})") from None
        else:
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                         processes=self.processes, dashboard_address=None,
                                         silence_logs=40)
            self._client = Client(self._cluster)
        return self._client

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def __enter__(self) -> Engine:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def from_args(args: argparse.Namespace, progress: bool = True) -> Engine:
    """The Engine of a command line's --workers / --scheduler / --ranks."""
    return Engine(workers=getattr(args, "workers", None), scheduler=getattr(args, "scheduler", None),
                  ranks=getattr(args, "ranks", 1) or 1, progress=progress)


def add_arguments(p: argparse.ArgumentParser, ranks: bool = False) -> None:
    """The options of a study command that runs on an engine: --quiet, then the engine's."""
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--workers", type=int, metavar="N",
                   help="run the independent variants on a local Dask cluster of N worker "
                        "processes (default: serially, in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run them on the workers of a running Dask scheduler, e.g. tcp://host:8786 "
                        "(docs/design.md: a batch-system recipe)")
    if ranks:
        p.add_argument("--ranks", type=int, default=1, metavar="K",
                       help="with --workers/--scheduler: each continuum task runs under mpirun -n K")


def _busy(client):
    """The keys of the tasks the workers are executing now (at most one per worker thread)."""
    try:
        info = client.scheduler_info()["workers"]
        processing = client.processing()
    except Exception:                            # noqa: BLE001 - progress only
        return []
    return [k for w, v in info.items() for k in list(processing.get(w, ()))[:v.get("nthreads", 1)]]


def _workers_in_processes(client):
    """True when every worker of ``client`` runs in a process other than this one, False
    when every one runs in this process (threads), None for a mix or no workers."""
    here = (socket.gethostname(), os.getpid())
    try:
        where = client.run(lambda: (socket.gethostname(), os.getpid()))
    except Exception:                            # noqa: BLE001 - a description only
        return None
    apart = {tuple(w) != here for w in where.values()}
    return apart.pop() if len(apart) == 1 else None


def _numba_threads(client):
    """Numba threads per task: the machine's cores shared among the workers on it."""
    try:
        info = client.scheduler_info()["workers"]
    except Exception:                            # noqa: BLE001
        return 1
    per_host = {}
    for w in info.values():
        host = w.get("host")
        per_host[host] = per_host.get(host, 0) + w.get("nthreads", 1)
    return max(1, (os.cpu_count() or 1) // max(per_host.values(), default=1))


@contextlib.contextmanager
def numba_threads(n: int | None) -> Iterator[None]:
    """Run the block with ``n`` threads for the numba kernels (None: as they are), restored after.

    A study of several tasks runs each on one thread (``study_threads``): its tasks are
    many small solves, where the tethered kernel's parallel loop costs more than it gains
    (a 20 x 20 tethered map, serial: 20 s on one numba thread, 78-83 s on two); a single
    task keeps the machine's threads (a tethered 1-4 N load point: 1.5-1.7x faster on two).
    """
    if n is None or "numba" not in sys.modules:
        yield
        return
    import numba
    before = numba.get_num_threads()
    limit = numba.config.NUMBA_NUM_THREADS      # type: ignore[attr-defined]  # set by numba.config at import
    numba.set_num_threads(min(n, limit))
    try:
        yield
    finally:
        numba.set_num_threads(before)


def study_threads(n_tasks: int) -> int | None:
    """numba threads per task of a study of n_tasks tasks: 1 for several, None for one."""
    return 1 if n_tasks > 1 else None


def _run_task(fn, task, ranks, threads):
    """One task in a worker (or here): fn(*task), under mpirun when ranks > 1, with
    ``threads`` numba threads (numba_threads)."""
    with numba_threads(threads):
        return run_under_mpi(fn, task, ranks) if ranks > 1 else fn(*task)


def run_under_mpi(fn: Callable[..., Any], task: Sequence[Any], ranks: int) -> Any:
    """fn(*task) on ``ranks`` MPI ranks in a child ``mpirun``; returns rank 0's result
    (fn's own: Any)."""
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        raise InputError("--ranks: no mpirun on PATH (install mpi-default-bin)")
    with tempfile.TemporaryDirectory(prefix="superlub-mpi-") as tmp:
        job, result = Path(tmp) / "task.pkl", Path(tmp) / "result.pkl"
        job.write_bytes(pickle.dumps((fn, task)))
        env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_", "PMI_"))}
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                   PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
        proc = subprocess.Popen([mpirun, "-n", str(ranks), "--oversubscribe", sys.executable, "-m",
                                 "continuum.studies.distributed", str(job), str(result)],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        tail: collections.deque[str] = collections.deque(maxlen=3)
        assert proc.stdout is not None
        for line in proc.stdout:            # the task's progress lines as they come
            sys.stderr.write(line)
            sys.stderr.flush()
            if line.strip():
                tail.append(line.strip())
        code = proc.wait()
        if code or not result.exists():
            error = result.with_suffix(".err")
            why = error.read_text() if error.exists() else " | ".join(tail)
            raise RuntimeError(f"mpirun -n {ranks} task failed (exit {code}): {why}")
        return pickle.loads(result.read_bytes())


def _mpi_main(job, result):
    """Entry of run_under_mpi's child: every rank runs the task, rank 0 keeps the result, or
    the task's error beside it (RESULT.err: its one line, not mpirun's banner)."""
    from mpi4py import MPI
    fn, task = pickle.loads(Path(job).read_bytes())
    try:
        out = fn(*task)
    except BaseException as exc:
        if MPI.COMM_WORLD.rank == 0:
            Path(result).with_suffix(".err").write_text(f"{type(exc).__name__}: {exc}")
        raise
    if MPI.COMM_WORLD.rank == 0:
        Path(result).write_bytes(pickle.dumps(out))


if __name__ == "__main__":
    _mpi_main(*sys.argv[1:3])
