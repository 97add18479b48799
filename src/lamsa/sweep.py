"""Parameter sweeps: (beta, tau, H) grids -> xarray.Dataset, in-process or on dask.distributed.

Beyond the paper (SI "Phase diagram" samples a grid point by point with Chebfun).
The unit of work is a *chunk*: one damping H and a block of tau values, every beta
at once, solved column by column with the certified first-passage solver
:func:`lamsa.core.shell.sweep_kernels.solve_column` (one modal sum S(T; tau, H)
serves the whole beta column because R = 1/(2 beta) - F0(beta) S).

Execution: in-process (``scheduler=None``), a fresh ``LocalCluster``
(``scheduler="local"``) or an existing cluster (``scheduler="tcp://host:port"``).
Storage: ``.nc`` (netCDF, written at the end) or ``.zarr`` (written chunk by chunk
together with a ``chunk_done`` flag, so ``resume=True`` continues an interrupted
sweep without recomputing finished chunks).
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path
from typing import Callable, Iterable

import numpy as np
import xarray as xr

from lamsa.core.shell.jump import DEFAULT_RTOL
from lamsa.core.shell.sweep_kernels import solve_column

__all__ = ["sweep", "phase_diagram", "sweep_nonlinear", "solve_chunk", "open_sweep", "boundary",
           "SweepError"]

VARIABLES = ("jumped", "t_jump", "t_jump_over_T1", "efficiency_percent", "margin",
             "t_jump_error", "certified")


class SweepError(ValueError):
    """A user-facing problem with a sweep (bad output path, unreachable scheduler...)."""


def _version() -> str:
    from lamsa import __version__

    return __version__


def solve_chunk(beta, taus, H, sign=-1, modes="converged", rtol=DEFAULT_RTOL, t_rtol=1e-6,
                threads: int = 1):
    """Solve every (beta, tau) of one chunk at damping H; arrays of shape (len(beta), len(taus)).

    Module level and picklable: this is what dask workers run.  ``threads`` > 1 solves
    the columns on a thread pool (the compiled kernels release the GIL); each column
    is solved exactly as with one thread, so the result does not depend on it.
    """
    beta = np.asarray(beta, dtype=float)
    taus = np.asarray(taus, dtype=float)
    nb, nt = beta.size, taus.size
    out = {
        "jumped": np.zeros((nb, nt), bool),
        "t_jump": np.full((nb, nt), np.nan),
        "t_jump_error": np.full((nb, nt), np.nan),
        "efficiency_percent": np.zeros((nb, nt)),
        "margin": np.full((nb, nt), np.nan),
        "certified": np.zeros((nb, nt), bool),
        "fallback": np.zeros((nb, nt), bool),
        "n_modes": np.zeros(nt, np.int64),
    }
    def one(tau):
        return solve_column(float(tau), float(H), beta, sign, modes, rtol=rtol, t_rtol=t_rtol)

    if threads > 1 and nt > 1:
        cols = list(_thread_pool(threads).map(one, taus))
    else:
        cols = [one(tau) for tau in taus]
    for k, c in enumerate(cols):
        out["jumped"][:, k] = c.jumped
        out["t_jump"][:, k] = c.t_jump
        out["t_jump_error"][:, k] = c.t_jump_error
        out["efficiency_percent"][:, k] = c.efficiency_percent
        out["margin"][:, k] = c.margin
        out["certified"][:, k] = c.certified
        out["fallback"][:, k] = c.fallback
        out["n_modes"][k] = c.n_modes
    w1 = math.sqrt(max(math.pi**4 - 0.25 * float(H) ** 2, 0.0))
    out["t_jump_over_T1"] = out["t_jump"] * w1 / (2 * math.pi) if w1 > 0 else out["t_jump"] * np.nan
    return out


_POOLS: dict = {}


def _thread_pool(threads: int):
    """A process-wide pool with ``threads`` workers, reused by every chunk: its threads keep
    their step tables (sweep_kernels.step_table is per thread) from chunk to chunk."""
    from concurrent.futures import ThreadPoolExecutor

    pool = _POOLS.get(threads)
    if pool is None:
        pool = _POOLS[threads] = ThreadPoolExecutor(max_workers=threads,
                                                    thread_name_prefix="lamsa-sweep")
    return pool


def _skeleton(beta, tau, damping, attrs) -> xr.Dataset:
    shape = (damping.size, beta.size, tau.size)
    dims = ("damping", "beta", "tau")
    data = {
        "jumped": (dims, np.zeros(shape, bool)),
        "t_jump": (dims, np.full(shape, np.nan)),
        "t_jump_over_T1": (dims, np.full(shape, np.nan)),
        "efficiency_percent": (dims, np.full(shape, np.nan)),
        "margin": (dims, np.full(shape, np.nan)),
        "t_jump_error": (dims, np.full(shape, np.nan)),
        "certified": (dims, np.zeros(shape, bool)),
        "fallback": (dims, np.zeros(shape, bool)),
        "n_modes": (("damping", "tau"), np.zeros((damping.size, tau.size), np.int64)),
        "chunk_done": (("damping", "tau"), np.zeros((damping.size, tau.size), bool)),
    }
    ds = xr.Dataset(data, coords={"damping": damping, "beta": beta, "tau": tau}, attrs=attrs)
    desc = {
        "jumped": "R(T) reaches 0 (SI eq:R)",
        "t_jump": "lift-off time T_jump [-], NaN where the shell does not jump",
        "t_jump_over_T1": "T_jump/T1, T1 = 2 pi/omega_1",
        "efficiency_percent": "100 K_trans/E0 [%] (SI 'Efficiency of jumping')",
        "margin": "smallest local minimum of R before lift-off (jump) or smallest R (no jump)",
        "t_jump_error": "certified bound on the error of t_jump [-]",
        "certified": "answer proven for the full modal series",
        "fallback": "point re-solved one by one with lamsa.core.shell.jump.jump",
        "chunk_done": "the chunk holding this (H, tau) column is written (resume bookkeeping)",
    }
    for k, v in desc.items():
        ds[k].attrs["description"] = v
    return ds


def _chunks(n_damping: int, n_tau: int, tau_block: int):
    for h in range(n_damping):
        for a in range(0, n_tau, tau_block):
            yield h, a, min(a + tau_block, n_tau)


def _make_client(scheduler):
    """A dask.distributed Client for 'local' (fresh LocalCluster) or an address."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover
        raise SweepError("dask.distributed is not installed") from exc
    if scheduler == "local":
        # threads (the compiled kernels release the GIL): no re-import of __main__
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                               dashboard_address=None)
        return Client(cluster), cluster
    try:
        client = Client(scheduler, timeout="5s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"cannot reach the dask scheduler at {scheduler!r}: {exc}") from None
    return client, None


def run_tasks(func: Callable, tasks: list[tuple], scheduler=None, client=None,
              progress: bool = False, label: str = "sweep") -> Iterable[tuple[int, object]]:
    """Run ``func(*task)`` for every task; yields (index, result) as they complete.

    ``scheduler``: None (in-process), 'local' or an address; or pass a ``client``.
    """
    bar = _Progress(len(tasks), label) if progress else None
    own = None
    try:
        if client is None and scheduler is not None:
            client, own = _make_client(scheduler)
        if client is None:
            for i, task in enumerate(tasks):
                res = func(*task)
                if bar:
                    bar.advance()
                yield i, res
            return
        from distributed import as_completed

        futures = [client.submit(func, *task, pure=False) for task in tasks]
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in as_completed(futures):
            res = fut.result()
            if bar:
                bar.advance()
            yield index[fut.key], res
    finally:
        if bar:
            bar.close()
        if own is not None:
            client.close()
            own.close()


class _Progress:
    """A rich progress bar (only used on a terminal)."""

    def __init__(self, total: int, label: str):
        from rich.progress import Progress

        self._p = Progress(transient=True)
        self._p.start()
        self._task = self._p.add_task(label, total=total)

    def advance(self):
        self._p.advance(self._task)

    def close(self):
        self._p.stop()


def _check_output(path: Path | None, overwrite: bool, resume: bool) -> str | None:
    if path is None:
        return None
    name = str(path)
    kind = "zarr" if name.endswith(".zarr") else "netcdf" if name.endswith(".nc") else None
    if kind is None:
        raise SweepError(f"output must end in .nc or .zarr, got {name!r}")
    if resume and kind != "zarr":
        raise SweepError("--resume needs a .zarr output (netCDF is written only at the end)")
    if path.exists() and not (overwrite or resume):
        raise SweepError(f"output {name!r} exists; pass --overwrite or --resume")
    return kind


def sweep(beta, tau, damping, *, sign: int = -1, modes="converged", rtol: float = DEFAULT_RTOL,
          t_rtol: float = 1e-6, scheduler=None, client=None, output=None, overwrite: bool = False,
          resume: bool = False, tau_block: int | None = None, progress: bool | None = None,
          max_chunks: int | None = None, threads: int | None = None) -> xr.Dataset:
    """Phase diagram over the grid beta x tau x damping (beyond the paper; SI "Phase diagram").

    Parameters
    ----------
    beta, tau, damping : array_like
        Grid values: beta > 0, tau >= 0, H >= 0 [-] (SI eq:groups).
    modes : 'converged' | 'paper' | int
        Mode policy (see :func:`lamsa.core.shell.jump.jump`).
    scheduler : None | 'local' | str
        In-process, a fresh 2-worker LocalCluster, or a dask scheduler address.
    output : path, optional
        ``*.nc`` or ``*.zarr``; zarr is written chunk by chunk and can be resumed.
    resume : bool
        Continue an interrupted zarr sweep: finished chunks are kept, not recomputed.
    max_chunks : int, optional
        Stop after this many chunks (used to test interruption and resume).
    threads : int, optional
        Threads per chunk for the tau columns; default: the CPU count in-process and
        1 on dask (its workers are already parallel).  Results do not depend on it.

    Returns
    -------
    xarray.Dataset
        Dimensions (damping, beta, tau); variables jumped, t_jump (NaN where no jump),
        t_jump_over_T1, efficiency_percent, margin, t_jump_error, certified, fallback.
    """
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    damping = np.atleast_1d(np.asarray(damping, dtype=float))
    for name, arr, lo in (("beta", beta, 0.0), ("tau", tau, None), ("damping", damping, None)):
        if arr.size == 0 or not np.all(np.isfinite(arr)):
            raise SweepError(f"{name}: needs at least one finite value")
        if (lo is not None and np.any(arr <= lo)) or np.any(arr < 0):
            raise SweepError(f"{name}: values must be {'> 0' if lo is not None else '>= 0'}")
    path = Path(output) if output is not None else None
    kind = _check_output(path, overwrite, resume)
    if tau_block is None:
        tau_block = max(1, min(32, math.ceil(tau.size / 8)))
    if progress is None:
        progress = sys.stderr.isatty()
    attrs = {
        "title": "lamsa phase diagram of the linear shell (SI 'Phase diagram')",
        "mode_policy": str(modes),
        "rtol": rtol,
        "t_rtol": t_rtol,
        "curvature_sign": int(sign),
        "method": "certified first passage of S(T; tau, H) per tau column "
                  "(lamsa.core.shell.sweep_kernels), fallback lamsa.core.shell.jump.jump",
        "lamsa_version": _version(),
        "tau_block": int(tau_block),
    }
    ds = None
    if kind == "zarr" and resume and path.exists():
        ds = xr.open_zarr(path, consolidated=False).load()
        for name, arr in (("beta", beta), ("tau", tau), ("damping", damping)):
            if ds[name].size != arr.size or not np.array_equal(ds[name].values, arr):
                raise SweepError(f"--resume: the stored {name} axis differs from the requested one")
        if ds.attrs.get("mode_policy") != str(modes) or int(ds.attrs.get("tau_block", -1)) != tau_block:
            raise SweepError("--resume: the stored sweep used another mode policy or chunking")
    if ds is None:
        ds = _skeleton(beta, tau, damping, attrs)
        if kind == "zarr":
            enc = {v: {"chunks": (1, beta.size, tau_block)} for v in ds.data_vars
                   if ds[v].ndim == 3}
            enc.update({v: {"chunks": (1, tau_block)} for v in ("n_modes", "chunk_done")})
            ds.to_zarr(path, mode="w", encoding=enc, consolidated=False)
    todo = [(h, a, b) for h, a, b in _chunks(damping.size, tau.size, tau_block)
            if not bool(ds["chunk_done"].values[h, a:b].all())]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    if threads is None:
        threads = (os.cpu_count() or 1) if (scheduler is None and client is None) else 1
    tasks = [(beta, tau[a:b], float(damping[h]), sign, modes, rtol, t_rtol, int(threads))
             for h, a, b in todo]
    for i, res in run_tasks(solve_chunk, tasks, scheduler, client, progress, "phase diagram"):
        h, a, b = todo[i]
        for v in ("jumped", "t_jump", "t_jump_over_T1", "efficiency_percent", "margin",
                  "t_jump_error", "certified", "fallback"):
            ds[v].values[h, :, a:b] = res[v]
        ds["n_modes"].values[h, a:b] = res["n_modes"]
        ds["chunk_done"].values[h, a:b] = True
        if kind == "zarr":
            part = ds.isel(damping=slice(h, h + 1), tau=slice(a, b)).drop_vars(
                ["damping", "beta", "tau"])
            part.to_zarr(path, region={"damping": slice(h, h + 1), "beta": slice(None),
                                       "tau": slice(a, b)}, consolidated=False)
    ds.attrs["complete"] = int(bool(ds["chunk_done"].values.all()))
    if kind == "netcdf":
        if path.exists():
            os.remove(path)
        ds.to_netcdf(path)
    return ds


#: the phase-diagram sweep under its result name
phase_diagram = sweep


def open_sweep(path) -> xr.Dataset:
    """Open a stored sweep (``.nc`` or ``.zarr``) into memory."""
    p = str(path)
    if p.endswith(".zarr"):
        return xr.open_zarr(p, consolidated=False).load()
    return xr.load_dataset(p)


def _nonlinear_point(K, beta, tau, H, protocol, n_segments, kwargs):
    from lamsa.core.rod import nonlinear_jump

    r = nonlinear_jump(K, beta, tau, H, protocol=protocol, n_segments=n_segments, **kwargs)
    return bool(r.jumped), float(r.t_jump), float(r.efficiency_percent)


def sweep_nonlinear(K, tau, *, beta: float, H: float = 0.0, protocol: str = "exponential",
                    n_segments: int = 32, scheduler=None, client=None, progress: bool = False,
                    **kwargs) -> xr.Dataset:
    """Sweep of the non-linear rod (:func:`lamsa.core.rod.nonlinear_jump`) over K x tau.

    Beyond the paper; runs on the same in-process / dask path as :func:`sweep`.
    Returns a Dataset with dimensions (K, tau) and variables jumped, t_jump,
    efficiency_percent.
    """
    K = np.atleast_1d(np.asarray(K, dtype=float))
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    tasks = [(float(k), float(beta), float(t), float(H), protocol, n_segments, kwargs)
             for k in K for t in tau]
    shape = (K.size, tau.size)
    jumped = np.zeros(shape, bool)
    tj = np.full(shape, np.nan)
    eff = np.full(shape, np.nan)
    for i, (j_, t_, e_) in run_tasks(_nonlinear_point, tasks, scheduler, client, progress,
                                     "non-linear sweep"):
        a, b = divmod(i, tau.size)
        jumped[a, b], tj[a, b], eff[a, b] = j_, t_, e_
    return xr.Dataset(
        {"jumped": (("K", "tau"), jumped), "t_jump": (("K", "tau"), tj),
         "efficiency_percent": (("K", "tau"), eff)},
        coords={"K": K, "tau": tau},
        attrs={"beta": beta, "damping": H, "protocol": protocol, "n_segments": n_segments,
               "lamsa_version": _version()},
    )


def boundary(beta, H: float, *, tau_min: float = 1e-3, tau_max: float | None = None,
             n_scan: int = 120, tol: float = 1e-4, modes="converged", sign: int = -1,
             rtol: float = DEFAULT_RTOL) -> dict:
    """Largest jumping tau for each beta and every interval of jumping tau (beyond the paper).

    Scans ``n_scan`` log-spaced tau in [tau_min, tau_max] (each scan point one column,
    all beta at once), then bisects every change of ``jumped`` to relative width
    ``tol``.  Intervals narrower than the scan spacing can be missed (the spacing is
    reported).  Compare with SI eq:tauboundary, tau = 24 beta/pi^3.

    Returns
    -------
    dict
        ``beta``, ``tau_boundary`` (upper end of the highest jumping interval, NaN if
        none), ``intervals`` (per beta a list of [tau_lo, tau_hi]; tau_lo = tau_min when
        the shell jumps at tau_min), ``tau_asymptotic`` (24 beta/pi^3), ``tolerance``,
        ``scan_ratio`` (ratio of successive scan points), ``damping``.
    """
    from lamsa.core.shell.asymptotics import tau_boundary as tau_asym

    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    if tau_max is None:
        tau_max = 3.0 * max(float(tau_asym(beta.max())), 0.3)

    def jumped_at(tau, betas):
        return solve_column(float(tau), float(H), betas, sign, modes, rtol=rtol).jumped

    while True:
        grid = np.geomspace(tau_min, tau_max, n_scan)
        J = np.stack([jumped_at(t, beta) for t in grid], axis=1)  # (beta, tau)
        if not J[:, -1].any() or tau_max > 1e4:
            break
        tau_max *= 4.0
    intervals, top = [], []
    for i, b in enumerate(beta):
        row = J[i]
        edges = []
        for k in range(n_scan - 1):
            if row[k] != row[k + 1]:
                lo, hi = grid[k], grid[k + 1]
                j_lo = row[k]
                while hi - lo > tol * lo:
                    mid = math.sqrt(lo * hi)
                    if jumped_at(mid, np.array([b]))[0] == j_lo:
                        lo = mid
                    else:
                        hi = mid
                edges.append((lo, hi, bool(j_lo)))
        ivs = []
        start = float(grid[0]) if row[0] else None
        for lo, hi, was_jumping in edges:
            if was_jumping:
                ivs.append([start, float(lo)])
                start = None
            else:
                start = float(hi)
        if start is not None:
            ivs.append([start, float(grid[-1])])
        intervals.append(ivs)
        top.append(ivs[-1][1] if ivs else math.nan)
    return {
        "beta": beta.tolist(),
        "tau_boundary": top,
        "intervals": intervals,
        "tau_asymptotic": np.atleast_1d(tau_asym(beta)).tolist(),
        "tolerance": tol,
        "scan_ratio": float(grid[1] / grid[0]),
        "damping": float(H),
    }
