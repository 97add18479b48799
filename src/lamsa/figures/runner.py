"""Make many registered figures, in this process or in worker processes (issue 20).

Beyond the paper (the runner of ``lamsa reproduce``; docs/cli.md, "The full reproduction").

A figure is one piece of work unless it declares ``jobs`` (:class:`lamsa.figures.Job`):
the independent computations it asks for through :func:`lamsa.figures.shared`.  With
``workers > 1`` the runner starts every job and every job-less figure in a pool of worker
processes, longest first (by their ``cost`` hints), and draws a figure with jobs once all
its jobs are done, handing their results to the worker's run cache; a job that several
figures declare is computed once.  A figure's results do not depend on where it is made:
a job is the same call that the figure makes itself when run alone (``shared`` computes
it inline outside a run), so a serial and a parallel run compute the same numbers.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from . import Figure, run_cache

__all__ = ["FigureDone", "make_figures", "MAX_WORKERS"]

#: most worker processes ``lamsa reproduce --workers`` accepts (each holds the whole
#: plotting and numerical stack in memory, ~0.3-1 GB)
MAX_WORKERS = 32

#: rough CPU seconds of the full figures that declare no cost of their own (measured in
#: full runs, docs/cli.md), for the longest-first order only
COST_HINTS = {
    "fig2a_phase_regions": 60.0, "fig2b_phase_boundaries": 20.0, "fig4_efficiency": 25.0,
    "si_pessimal": 8.0, "si_phase_H0": 5.0, "si_phase_H001": 5.0,
    "release_beta10_tau0.01_H0.1": 3.0, "elastica_shapes": 10.0,
    "nonlinear_vs_linear": 10.0, "nonlinear_filmstrip": 13.0,
}

# worker processes: one thread each for BLAS/OpenMP (the figures' linear algebra is small;
# the processes are the parallelism), unless the user set these
_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@dataclass
class FigureDone:
    """One finished figure: its files (in its private folder), wall and CPU seconds.

    ``wall_s``/``cpu_s``: the drawing plus the figure's share of its jobs (a job that n
    figures declare counts 1/n to each); ``jobs_cpu_s``: that share of the jobs alone.
    """

    name: str
    paths: list
    wall_s: float
    cpu_s: float
    jobs_cpu_s: float = 0.0
    outdir: Path = field(default=Path("."))


def _init_worker():
    for var in _THREAD_VARS:
        os.environ.setdefault(var, "1")


def _run_job(job):
    t0, c0 = time.perf_counter(), time.process_time()
    result = job.run()
    return result, time.perf_counter() - t0, time.process_time() - c0


def _make_figure(fig: Figure, outdir: str, quick: bool, prefill: dict):
    t0, c0 = time.perf_counter(), time.process_time()
    with run_cache(prefill):
        paths = [str(p) for p in fig.make(Path(outdir), quick)]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    import sys

    if "matplotlib.pyplot" in sys.modules:  # a long-lived worker: free what was drawn
        sys.modules["matplotlib.pyplot"].close("all")
    return paths, wall, cpu


def make_figures(figs: list[Figure], workdir: Path, quick: bool, *, workers: int = 1,
                 on_done: Callable[[FigureDone], None] | None = None,
                 on_status: Callable[[str], None] | None = None) -> list[FigureDone]:
    """Make ``figs``, each into its own folder ``workdir/<name>``; ``on_done`` is called in
    this process as each finishes (in the order they finish; in the given order when
    ``workers == 1``), ``on_status`` with a one-line state of the run (which figures are
    being made, how many are left).  Returns the :class:`FigureDone` in the given order.
    """
    if not 1 <= workers <= MAX_WORKERS:
        raise ValueError(f"workers must be in [1, {MAX_WORKERS}], got {workers}")
    done: dict[str, FigureDone] = {}

    def finish(rec: FigureDone):
        done[rec.name] = rec
        if on_done is not None:
            on_done(rec)

    if workers == 1:
        # results that several figures share are computed once in this run
        with run_cache():
            for k, fig in enumerate(figs):
                if on_status is not None:
                    on_status(f"figure {k + 1}/{len(figs)}: {fig.name} "
                              f"({len(figs) - k - 1} left after it)")
                sub = _outdir(workdir, fig.name)
                t0, c0 = time.perf_counter(), time.process_time()
                paths = fig.make(sub, quick)
                finish(FigureDone(fig.name, list(paths), time.perf_counter() - t0,
                                  time.process_time() - c0, outdir=sub))
        return [done[f.name] for f in figs]
    _parallel(figs, workdir, quick, workers, finish, on_status)
    return [done[f.name] for f in figs]


def _cost(fig: Figure) -> float:
    return COST_HINTS.get(fig.name, fig.cost) if fig.cost == 1.0 else fig.cost


def _outdir(workdir: Path, name: str) -> Path:
    sub = Path(workdir) / name
    sub.mkdir(parents=True, exist_ok=True)
    return sub


def _parallel(figs, workdir, quick, workers, finish, on_status):
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    jobs: dict = {}        # key -> Job (each distinct call once)
    users: dict = {}       # key -> names of the figures that declared it
    needs: dict = {}       # figure name -> its job keys
    for fig in figs:
        keys = []
        for job in (fig.jobs(quick) if fig.jobs is not None else []):
            key = job.key()
            if key in keys:
                continue
            keys.append(key)
            jobs.setdefault(key, job)
            users.setdefault(key, []).append(fig.name)
        needs[fig.name] = keys
    by_name = {f.name: f for f in figs}
    results: dict = {}
    job_cost: dict = {}    # name -> [wall, cpu] of its share of the jobs
    left = {name: set(keys) for name, keys in needs.items()}
    # spawn, not fork: the parent may hold threads (the progress display) and numba state
    ctx = multiprocessing.get_context("spawn")
    ex = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker)
    running: dict = {}     # future -> ("job", key) or ("fig", name)
    try:
        first = [(job.cost, "job", key) for key, job in jobs.items()]
        first += [(_cost(by_name[n]), "fig", n) for n, keys in needs.items() if not keys]
        first.sort(key=lambda c: -c[0])  # longest first

        def submit_fig(name):
            sub = _outdir(workdir, name)
            prefill = {k: results[k] for k in needs[name]}
            running[ex.submit(_make_figure, by_name[name], str(sub), quick, prefill)] = \
                ("fig", name)

        for _, kind, what in first:
            if kind == "job":
                running[ex.submit(_run_job, jobs[what])] = ("job", what)
            else:
                submit_fig(what)
        while running:
            if on_status is not None:
                busy = sorted({users[w][0] if k == "job" else w
                               for f, (k, w) in running.items() if f.running()})
                on_status(f"{len(by_name) - len(left)}/{len(by_name)} figures done, "
                          f"{len(left)} left; making {', '.join(busy) or '...'} "
                          f"({workers} workers)")
            fin, _ = wait(list(running), timeout=1.0, return_when=FIRST_COMPLETED)
            for fut in fin:
                kind, what = running.pop(fut)
                if kind == "job":
                    result, wall, cpu = fut.result()
                    results[what] = result
                    share = len(users[what])
                    for name in users[what]:
                        c = job_cost.setdefault(name, [0.0, 0.0])
                        c[0] += wall / share
                        c[1] += cpu / share
                        left[name].discard(what)
                        if not left[name]:
                            submit_fig(name)
                else:
                    paths, wall, cpu = fut.result()
                    jw, jc = job_cost.get(what, (0.0, 0.0))
                    left.pop(what)
                    finish(FigureDone(what, [Path(p) for p in paths], wall + jw, cpu + jc,
                                      jobs_cpu_s=jc, outdir=Path(workdir) / what))
    except BaseException:
        # a failed figure (or an interrupt): do not wait minutes for the other workers
        ex.shutdown(wait=False, cancel_futures=True)
        for proc in list((getattr(ex, "_processes", None) or {}).values()):
            proc.terminate()
        raise
    ex.shutdown(wait=True)
