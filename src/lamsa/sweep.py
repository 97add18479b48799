"""Parameter sweeps: (beta, tau, H) grids -> xarray.Dataset, in-process or on dask.distributed.

Beyond the paper (SI "Phase diagram" samples a grid point by point with Chebfun).
The unit of work is a *chunk*: one damping H and a block of tau values, every beta
at once, solved column by column with the certified first-passage solver
:func:`lamsa.core.shell.sweep_kernels.solve_column` (one modal sum S(T; tau, H)
serves the whole beta column because R = 1/(2 beta) - F0(beta) S).

Small grids (at most :data:`SMALL_GRID_POINTS` points, modelled at under
:data:`SMALL_GRID_COST_S` s of CPU) are solved point by point with the numba-free
:func:`lamsa.core.shell.jump.jump` instead, which spares the ~1 s numba costs to import and
to load its caches (issue 20, cold start; docs/phase.md "Small grids"); a chunk with a
point jump() cannot certify as tightly as the columns goes to the column solver.

Execution: in-process (``scheduler=None``), a fresh ``LocalCluster``
(``scheduler="local"``) or an existing cluster (``scheduler="tcp://host:port"``).
Storage: ``.nc`` (netCDF, written atomically at the end) or ``.zarr`` (written block by
block with a checksum and a done-mark, :mod:`lamsa.store`, so ``resume=True`` continues
an interrupted sweep without recomputing intact blocks; docs/sweeps.md).
"""

from __future__ import annotations

import math
import os
import shutil
import sys
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from lamsa.core.shell import efficiency_cost as _ec
from lamsa.core.shell.jump import DEFAULT_RTOL
from lamsa.store import (
    BLOCK_VARIABLES,
    STORE_FORMAT,
    StoreError,
    axes_checksum,
    block_checksum,
    blocks,
    fault,
)

__all__ = ["sweep", "sweep_arrays", "SweepArrays", "phase_diagram", "sweep_nonlinear", "solve_chunk", "open_sweep", "boundary",
           "SweepError", "DEFAULT_TIMEOUT", "efficiency_curve_columns", "solve_chunk_points",
           "small_grid_cost", "SMALL_GRID_POINTS", "SMALL_GRID_COST_S"]

#: seconds any wait on dask.distributed may last before the sweep gives up (SweepError)
DEFAULT_TIMEOUT = 60.0

VARIABLES = ("jumped", "t_jump", "t_jump_over_T1", "efficiency_percent", "margin",
             "t_jump_error", "certified")


class SweepError(ValueError):
    """A user-facing problem with a sweep (bad output path, unreachable scheduler...)."""


class _LazyModule:
    """``xr.X`` imports xarray on first use: a phase sweep written to netCDF never needs
    it (xarray and what its duck-array checks pull in, dask and pint, cost ~2 s of CPU:
    issue 20, cold start)."""

    def __init__(self, name: str):
        self._name = name

    def __getattr__(self, attr):
        import importlib

        return getattr(importlib.import_module(self._name), attr)


xr = _LazyModule("xarray")


class SweepArrays:
    """A phase sweep as plain numpy arrays, the same content as the Dataset :func:`sweep`
    returns (beyond the paper; the CLI reads it without importing xarray).

    ``data`` maps each variable to (dims, array), in the Dataset's order; ``coords``
    holds damping, beta, tau; ``var_attrs`` the variables' attributes; ``attrs`` the
    Dataset's.  :meth:`to_dataset` wraps the same arrays (no copy) in an xarray.Dataset,
    :meth:`to_netcdf` writes the file ``Dataset.to_netcdf`` would write.
    """

    def __init__(self, data: dict, coords: dict, var_attrs: dict, attrs: dict):
        self.data, self.coords, self.var_attrs, self.attrs = data, coords, var_attrs, attrs
        self._ds = None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.coords[name] if name in self.coords else self.data[name][1]

    def to_dataset(self) -> xr.Dataset:
        """The xarray.Dataset over the same arrays (built once; later changes show in both)."""
        if self._ds is None:
            ds = xr.Dataset(self.data, coords=self.coords, attrs=self.attrs)
            for k, v in self.var_attrs.items():
                ds[k].attrs.update(v)
            self._ds = ds
            # from now on both views share the arrays (numpy data is wrapped, not copied)
            self.data = {k: (dims, ds[k].values) for k, (dims, _) in self.data.items()}
        return self._ds

    def to_netcdf(self, path) -> None:
        """Write ``path`` as ``to_dataset().to_netcdf(path)`` does, without xarray."""
        from lamsa.output import write_netcdf

        variables = [(k, dims, arr, self.var_attrs.get(k, {}))
                     for k, (dims, arr) in self.data.items()]
        variables += [(k, (k,), arr, {}) for k, arr in self.coords.items()]
        write_netcdf(path, variables, self.attrs)


def _version() -> str:
    from lamsa import __version__

    return __version__


def _empty_chunk(nb: int, nt: int) -> dict:
    """The arrays one chunk fills, shape (nb, nt): the same for the column and point paths."""
    return {
        "jumped": np.zeros((nb, nt), bool),
        "t_jump": np.full((nb, nt), np.nan),
        "t_jump_error": np.full((nb, nt), np.nan),
        "efficiency_percent": np.zeros((nb, nt)),
        "margin": np.full((nb, nt), np.nan),
        "certified": np.zeros((nb, nt), bool),
        "fallback": np.zeros((nb, nt), bool),
        "n_modes": np.zeros(nt, np.int64),
    }


def solve_chunk(beta, taus, H, sign=-1, modes="converged", rtol=DEFAULT_RTOL, t_rtol=1e-6,
                threads: int = 1):
    """Solve every (beta, tau) of one chunk at damping H; arrays of shape (len(beta), len(taus)).

    Module level and picklable: this is what dask workers run.  ``threads`` > 1 solves
    the columns on a thread pool (the compiled kernels release the GIL); each column
    is solved exactly as with one thread, so the result does not depend on it.
    """
    from lamsa.core.shell.sweep_kernels import ColumnPrep, solve_column

    beta = np.asarray(beta, dtype=float)
    taus = np.asarray(taus, dtype=float)
    delay = os.environ.get("LAMSA_FAULT_DELAY")  # fault injection for the test suite
    if delay:
        import time

        time.sleep(float(delay))
    nb, nt = beta.size, taus.size
    out = _empty_chunk(nb, nt)
    prep = ColumnPrep.of(beta, sign, rtol)  # the beta-only work, once for every column

    def one(tau):
        return solve_column(float(tau), float(H), beta, sign, modes, rtol=rtol, t_rtol=t_rtol,
                            prep=prep)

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


#: grids of at most this many points may be solved point by point with jump() (no numba)
SMALL_GRID_POINTS = 64
#: modelled CPU seconds of the point-by-point solves below which a grid takes that path:
#: numba's import and the first load of its caches cost ~0.8-1 s of CPU on a 2-core machine
#: (docs/phase.md "Small grids"), which the path spares
SMALL_GRID_COST_S = 0.8
#: the cost model of one jump() [s]: a fixed part and a part per mode (fitted to 120 random
#: points beta 0.1-100, tau 1e-3-10, H 0-10 on a 2-core machine: 0.03-0.08 ms per mode,
#: the medians of bins of the mode count; most points well under the model)
_POINT_COST_S = 5e-3
#: jump()'s certified T_jump bound is accepted up to this many times t_rtol max(T_jump, 1e-3):
#: the column solver's own brackets are a target, not a bound, of that width (on 4374 lift-offs
#: of beta 0.1-50 x tau 2e-3-3 x H 0, 0.1, 1 at t_rtol 1e-6: median 0.97, 90th percentile
#: 1.75, 99th 4.4 times it, 34 % above 1); jump()'s bound is usually the smaller of the two
T_RTOL_SLACK = 4.0
_POINT_COST_PER_MODE_S = 6e-5


def small_grid_cost(beta, tau, damping, sign: int = -1, modes="converged",
                    rtol: float = DEFAULT_RTOL, stop_above: float = math.inf) -> float:
    """Modelled CPU seconds of solving the grid point by point with jump() (beyond the
    paper; inf where the point path does not apply: more than :data:`SMALL_GRID_POINTS`
    points, tau = 0 or over-damped modes, which the column solver handles with its own
    fallbacks).  The count stops once it exceeds ``stop_above`` (each point's mode count
    costs ~1-6 ms to find), returning that partial sum."""
    from lamsa.core.shell.jump import resolve_modes
    from lamsa.core.shell.modal import ShellParameters

    beta, tau, damping = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (beta, tau, damping))
    if beta.size * tau.size * damping.size > SMALL_GRID_POINTS:
        return math.inf
    if np.any(tau == 0) or np.any(0.25 * damping**2 >= math.pi**4):
        return math.inf
    cost = 0.0
    for H in damping:
        for t in tau:
            for b in beta:
                n, _ = resolve_modes(ShellParameters(float(b), float(t), float(H), sign),
                                     modes, rtol)
                cost += _POINT_COST_S + _POINT_COST_PER_MODE_S * n
                if cost > stop_above:
                    return cost
    return cost


def solve_chunk_points(beta, taus, H, sign=-1, modes="converged", rtol=DEFAULT_RTOL,
                       t_rtol=1e-6, threads: int = 1):
    """:func:`solve_chunk` point by point with :func:`lamsa.core.shell.jump.jump` (beyond
    the paper; no numba, for small grids).

    Each point is accepted only if jump() certifies it and, for a lift-off, its certified
    error bound on T_jump is within :data:`T_RTOL_SLACK` times the column solver's target
    t_rtol max(T_jump, 1e-3) (the columns' own brackets reach that, see there);
    otherwise the whole chunk is solved by :func:`solve_chunk` (the column solver), so the
    ``certified`` flags are those the columns give.  Both solvers prove the same
    statements for the full modal series, so jumped agrees and the T_jump brackets
    overlap (tests/test_sweep_small.py).  ``fallback`` is False throughout (no column
    point was handed to jump()); ``n_modes`` is the largest count jump() used in the
    column; ``margin`` is jump()'s (as ``lamsa jump`` reports it).
    """
    from lamsa.core.shell.jump import jump

    b_arr = np.asarray(beta, dtype=float)
    t_arr = np.asarray(taus, dtype=float)
    nb, nt = b_arr.size, t_arr.size
    out = _empty_chunk(nb, nt)
    for k, tau in enumerate(t_arr):
        for i, b in enumerate(b_arr):
            r = jump(float(b), float(tau), float(H), sign, modes, rtol=rtol)
            if not r.certified or (r.jumped and not r.t_jump_error
                                   <= T_RTOL_SLACK * t_rtol * max(r.t_jump, 1e-3)):
                return solve_chunk(beta, taus, H, sign, modes, rtol, t_rtol, threads)
            out["jumped"][i, k] = r.jumped
            out["t_jump"][i, k] = r.t_jump
            out["t_jump_error"][i, k] = r.t_jump_error
            out["efficiency_percent"][i, k] = r.efficiency_percent
            out["margin"][i, k] = r.margin
            out["certified"][i, k] = True
            out["n_modes"][k] = max(out["n_modes"][k], r.n_modes)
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


def _skeleton(beta, tau, damping, attrs, tau_block: int) -> SweepArrays:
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
        "block_checksum": (("damping", "block"),
                           np.zeros((damping.size, math.ceil(tau.size / tau_block)), np.uint64)),
    }
    desc = {
        "jumped": "R(T) reaches 0 (SI eq:R)",
        "t_jump": "lift-off time T_jump [-], NaN where the shell does not jump",
        "t_jump_over_T1": "T_jump/T1, T1 = 2 pi/omega_1",
        "efficiency_percent": "100 K_trans/E0 [%] (SI 'Efficiency of jumping')",
        "margin": "smallest local minimum of R before lift-off (jump) or smallest R (no jump)",
        "t_jump_error": "certified bound on the error of t_jump [-]",
        "certified": "answer proven for the full modal series",
        "fallback": "point re-solved one by one with lamsa.core.shell.jump.jump",
        "chunk_done": "done-mark: the block holding this (H, tau) column and its checksum "
                      "are written (docs/sweeps.md)",
        "block_checksum": "64-bit BLAKE2b digest of block (H index, tau // tau_block) "
                          "(lamsa.store.block_checksum; 0: not written)",
    }
    return SweepArrays(data, {"damping": damping, "beta": beta, "tau": tau},
                       {k: {"description": v} for k, v in desc.items()}, attrs)


def _short(exc: BaseException) -> str:
    msg = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {msg[:160]}" if msg else type(exc).__name__


def _check_scheduler(scheduler) -> None:
    if scheduler is None or scheduler == "local":
        return
    text = str(scheduler)
    proto, sep, rest = text.partition("://")
    if not sep:
        proto, rest = "tcp", text
    host, colon, port = rest.rpartition(":")
    if proto not in ("tcp", "tls") or not colon or not host or not port.isdigit() \
            or not 0 < int(port) < 65536:
        raise SweepError(f"scheduler: expected 'local', tcp://HOST:PORT or tls://HOST:PORT, "
                         f"got {text!r}")


def _loopback_worker_class():
    from distributed import Worker

    class LoopbackWorker(Worker):
        """A worker whose HTTP server (health, metrics) serves no dashboard."""

        def __init__(self, *args, dashboard=False, **kwargs):
            super().__init__(*args, dashboard=False, **kwargs)

    return LoopbackWorker


def _local_cluster(dashboard: str | None):
    """A 2-worker LocalCluster in this process (threads; the compiled kernels release the
    GIL).  Workers talk over inproc://; the only sockets are the HTTP servers dask always
    starts (health, metrics), bound to 127.0.0.1.  No dashboard unless ``dashboard``
    (an address such as 127.0.0.1:8787) is given."""
    from distributed import LocalCluster

    sched = {"dashboard": dashboard is not None,
             "dashboard_address": dashboard if dashboard is not None else "127.0.0.1:0"}
    return LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                        dashboard_address=None, scheduler_kwargs=sched,
                        worker_dashboard_address="127.0.0.1:0",
                        worker_class=_loopback_worker_class())


def _connect(address: str, timeout: float):
    """A Client for ``address``; the whole connection (TCP connect and dask handshake)
    must succeed within ``timeout`` s.  Hand-written guard: dask's own connect timeout
    does not cover a peer that accepts the connection and never answers."""
    import threading

    from distributed import Client

    box: dict = {}

    def target():
        try:
            box["client"] = Client(address, timeout=f"{timeout}s", set_as_default=False)
        except BaseException as exc:  # reported below, in the caller's thread
            box["error"] = exc

    t = threading.Thread(target=target, name="lamsa-dask-connect", daemon=True)
    t.start()
    t.join(timeout + 2.0)
    if t.is_alive():
        raise SweepError(f"no dask scheduler answered at {address!r} within {timeout:g} s "
                         "(is a dask scheduler listening there?)")
    if "error" in box:
        exc = box["error"]
        hint = ""
        if str(address).startswith("tls://"):
            hint = ("; tls:// needs a dask TLS configuration (distributed.comm.tls.* in "
                    "the dask config)")
        raise SweepError(f"cannot connect to the dask scheduler at {address!r}: "
                         f"{_short(exc)}{hint}")
    return box["client"]


def _make_client(scheduler, timeout: float = DEFAULT_TIMEOUT, dashboard: str | None = None):
    """A dask.distributed Client for 'local' (fresh LocalCluster) or an address."""
    try:
        import distributed  # noqa: F401
    except ImportError as exc:  # pragma: no cover
        raise SweepError("scheduler= needs dask.distributed: pip install 'lamsa[dask]'") from exc
    if scheduler == "local":
        from distributed import Client

        try:
            cluster = _local_cluster(dashboard)
        except Exception as exc:  # e.g. a dashboard address that cannot be bound
            raise SweepError(f"cannot start the local dask cluster: {_short(exc)}") from None
        return Client(cluster, set_as_default=False), cluster
    return _connect(scheduler, timeout), None


class _QuietDask:
    """Silence dask's own log lines (reconnect attempts, tracebacks of a lost scheduler)
    while lamsa runs its own client: lamsa reports every failure in one line."""

    NAMES = ("distributed", "tornado", "asyncio")

    def __enter__(self):
        import logging

        names = [n for n in logging.root.manager.loggerDict
                 if n.split(".")[0] in self.NAMES] + list(self.NAMES)
        self._saved = [(logging.getLogger(n), logging.getLogger(n).level) for n in set(names)]
        for lg, _ in self._saved:
            lg.setLevel(logging.CRITICAL + 1)
        return self

    def __exit__(self, *exc):
        for lg, level in self._saved:
            lg.setLevel(level)
        return False


def silence_dask_logs() -> None:
    """For the CLI: keep dask's log lines off stderr for the rest of the process (a lost
    scheduler's client logs its reconnect failure after lamsa has reported it)."""
    try:
        import distributed  # noqa: F401  (configures its loggers on import)
    except ImportError:  # pragma: no cover
        return
    _QuietDask().__enter__()


def _health(client, timeout: float) -> str | None:
    """None if the scheduler answers and has a worker, else what is wrong."""
    address = getattr(client.scheduler, "address", "?")
    if client.status not in ("running", "newly-created"):
        return f"lost the connection to the dask scheduler at {address}"
    try:
        nthreads = client.nthreads(callback_timeout=timeout)
    except Exception as exc:
        return f"the dask scheduler at {address} does not answer ({_short(exc)})"
    if not nthreads:
        return f"the dask scheduler at {address} has no worker left"
    return None


def _why_lost(client, exc: BaseException | None = None) -> str:
    """What to say when a result is cancelled or its fetch fails: a scheduler that still
    answers but has no worker is "no worker left" (every worker was killed: its tasks are
    cancelled too), anything else is a lost scheduler connection."""
    address = getattr(client.scheduler, "address", "?")
    try:
        nthreads = client.nthreads(callback_timeout=2.0)
    except Exception:
        nthreads = None
    if nthreads is not None and not nthreads:
        return f"the dask scheduler at {address} has no worker left"
    detail = f" ({_short(exc)})" if exc is not None else ""
    return f"lost the connection to the dask scheduler at {address}{detail}"


def run_tasks(func: Callable, tasks: list[tuple], scheduler=None, client=None,
              progress: bool = False, label: str = "sweep", *,
              timeout: float = DEFAULT_TIMEOUT,
              dashboard: str | None = None,
              lookahead: bool = False) -> Iterable[tuple[int, object]]:
    """Run ``func(*task)`` for every task; yields (index, result) as they complete.

    ``lookahead`` (in-process only): start the next task while the current one finishes
    (two in flight), for tasks that spread their work on the shared column thread pool
    (:func:`solve_chunk` with threads > 1): the pool's queue then always holds columns, so
    no core idles at the end of a chunk waiting for its slowest column (issue 20).  Results
    are still yielded in task order, each computed exactly as without it.

    ``scheduler``: None (in-process), 'local' or an address; or pass a ``client``.
    On dask every wait is bounded: connecting, and any stretch of ``timeout`` seconds
    without a reachable scheduler or without a worker, end with :class:`SweepError`
    (one line); results yielded before are the caller's to keep.  A task's own run
    time is not bounded (a slow chunk is not a failure).
    """
    _check_scheduler(scheduler)
    bar = _Progress(len(tasks), label) if progress else None
    own = None
    quiet = None
    try:
        if client is None and scheduler is not None:
            quiet = _QuietDask().__enter__()
            client, own = _make_client(scheduler, timeout, dashboard)
            own = own or client
        if client is None and lookahead and len(tasks) > 1:
            yield from _run_lookahead(func, tasks, bar)
            return
        if client is None:
            for i, task in enumerate(tasks):
                res = func(*task)
                if bar:
                    bar.advance()
                yield i, res
            return
        yield from _run_on_dask(client, func, tasks, bar, timeout)
    finally:
        if bar:
            bar.close()
        if own is not None:
            _close_quietly(client, own)
        if quiet is not None:
            quiet.__exit__(None, None, None)


def _run_lookahead(func, tasks, bar):
    """In-process tasks with the next one started early (run_tasks ``lookahead``)."""
    from concurrent.futures import ThreadPoolExecutor

    ex = ThreadPoolExecutor(max_workers=2, thread_name_prefix="lamsa-chunk")
    ahead: list = []
    try:
        ahead = [ex.submit(func, *task) for task in tasks[:2]]
        for i in range(len(tasks)):
            res = ahead[0].result()
            ahead = ahead[1:]
            if i + 2 < len(tasks):
                ahead.append(ex.submit(func, *tasks[i + 2]))
            if bar:
                bar.advance()
            yield i, res
    finally:
        for fut in ahead:  # the consumer stopped early (max_chunks, an error): drop the rest
            fut.cancel()
        ex.shutdown(wait=True)


def _close_quietly(client, own) -> None:
    try:
        client.close(timeout=5)
    except Exception:  # a client whose scheduler is gone: nothing left to close cleanly
        pass
    if own is not client:
        try:
            own.close(timeout=5)
        except Exception:
            pass


def _run_on_dask(client, func, tasks, bar, timeout):
    import time

    try:
        from distributed import KilledWorker
    except ImportError:  # pragma: no cover
        from distributed.scheduler import KilledWorker
    futures = [client.submit(func, *task, pure=False) for task in tasks]
    index = {f.key: i for i, f in enumerate(futures)}
    pending = set(futures)
    poll = max(0.05, min(1.0, timeout / 10))
    bad_since, n_done, last_check = None, 0, time.monotonic()
    try:
        while pending:
            # Future.done() reads the client's local state (no round trip to the scheduler)
            done = {f for f in pending if f.done()}
            pending -= done
            if not done:
                time.sleep(0.02)
                if time.monotonic() - last_check < poll:
                    continue
            last_check = time.monotonic()
            for fut in done:
                if fut.status == "cancelled":
                    raise SweepError(f"{_why_lost(client)}: {n_done} "
                                     f"of {len(tasks)} chunks finished and kept")
                try:
                    res = fut.result(timeout=timeout)
                except KilledWorker as exc:
                    raise SweepError(f"a chunk killed every dask worker that ran it "
                                     f"({_short(exc)}); {n_done} of {len(tasks)} chunks "
                                     "finished and kept") from None
                except OSError as exc:  # CommClosedError, TimeoutError: the scheduler went
                    # away (or stopped answering) while this result was being fetched
                    raise SweepError(f"{_why_lost(client, exc)}: {n_done} of {len(tasks)} "
                                     "chunks finished and kept") from None
                n_done += 1
                if bar:
                    bar.advance()
                yield index[fut.key], res
            if done:
                bad_since = None
                continue
            asked = time.monotonic()
            problem = _health(client, timeout)
            if problem is None:
                bad_since = None
            elif bad_since is None:
                bad_since = asked  # an unanswered question counts from when it was asked
            elif time.monotonic() - bad_since >= timeout:
                raise SweepError(f"{problem} (waited {timeout:g} s): {n_done} of "
                                 f"{len(tasks)} chunks finished and kept")
    finally:
        if pending:
            try:
                client.cancel(list(pending), asynchronous=False, callback_timeout=2.0)
            except Exception:
                pass


class _Progress:
    """A rich progress bar on stderr (done of total, elapsed; only used on a terminal):
    stdout carries results.  Also the non-linear map's (lamsa.nonlinear_map)."""

    def __init__(self, total: int, label: str):
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
        )

        self._p = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                           TimeElapsedColumn(), console=Console(stderr=True), transient=True)
        self._p.start()
        self._task = self._p.add_task(label, total=total)

    def advance(self):
        self._p.advance(self._task)

    def close(self):
        self._p.stop()


def _check_output(path: Path | None, overwrite: bool, resume: bool) -> str | None:
    """Refuse a bad output before anything is computed; returns 'zarr', 'netcdf' or None."""
    from lamsa.output import OutputError, check_output_dir, check_output_path

    if path is None:
        return None
    name = str(path)
    kind = "zarr" if name.endswith(".zarr") else "netcdf" if name.endswith(".nc") else None
    if kind is None:
        raise SweepError(f"output must end in .nc or .zarr, got {name!r}")
    if resume and kind != "zarr":
        raise SweepError("--resume needs a .zarr output (netCDF is written only at the end)")
    if overwrite and resume:
        raise SweepError("--overwrite and --resume exclude each other")
    try:
        if kind == "netcdf":
            check_output_path(path, overwrite=overwrite)
        elif resume and path.exists():
            if not path.is_dir():
                raise OutputError(f"{path}: exists and is not a directory")
        else:
            check_output_dir(path, overwrite=overwrite)
    except OutputError as exc:
        raise SweepError(str(exc)) from None
    return kind


def _encoding(ds: xr.Dataset, tau_block: int) -> dict:
    nb = ds.sizes["beta"]
    enc = {v: {"chunks": (1, nb, tau_block)} for v in ds.data_vars if ds[v].ndim == 3}
    enc.update({v: {"chunks": (1, tau_block)} for v in ("n_modes", "chunk_done")})
    enc["block_checksum"] = {"chunks": (1, 1)}
    return enc


def _create_store(path: Path, ds: xr.Dataset, tau_block: int, *, move: bool) -> Path:
    """Write the empty store (metadata, coordinates, fill values) beside ``path`` in
    ``.NAME.lamsa-new/store.zarr``, mark it as lamsa's, and (``move``) rename it onto
    ``path`` only once complete: a run killed while creating leaves no store at ``path``
    (the leftover is removed by the next run).  Returns where the store is."""
    from lamsa.output import mark_dir, new_output_dir

    outer = new_output_dir(path, "new")
    inner = outer / "store.zarr"
    fault("create")
    ds.to_zarr(inner, mode="w-", encoding=_encoding(ds, tau_block), consolidated=False)
    fault("create")
    mark_dir(inner, kind="lamsa sweep store", store_format=STORE_FORMAT)
    if not move:
        return inner
    os.rename(inner, path)
    shutil.rmtree(outer)
    return path


def _store_arrays(group, path) -> dict:
    """The zarr arrays a block is written to; SweepError if one's metadata is unreadable."""
    arrays = {}
    for n in (*BLOCK_VARIABLES, "block_checksum", "chunk_done"):
        try:
            arrays[n] = group[n]
        except Exception as exc:  # a damaged zarr.json of one variable
            raise SweepError(f"{path}: the metadata of {n} is unreadable ({_short(exc)}); "
                             "recompute the store with --overwrite") from None
    return arrays


def _open_for_resume(path: Path, ds: xr.Dataset, tau_block: int, say):
    """Open a stored sweep for ``resume``: check that it is the same sweep, load its
    complete blocks (checksums verified) into ``ds``, clear the done-mark of damaged
    ones, repair unreadable coordinates.  Returns the writable zarr group."""
    import zarr

    from lamsa.store import StoreReport, _check_blocks, _Reader, open_group, read_axes

    try:
        read_axes(open_group(path), path)
        g = zarr.open_group(str(path), mode="r+")
        axes = read_axes(g, path)
    except StoreError as exc:
        raise SweepError(f"--resume: {exc}") from None
    attrs = axes["attrs"]
    beta, tau, damping = (ds[n].values for n in ("beta", "tau", "damping"))
    for name in ("beta", "tau", "damping"):
        stored = axes[name]
        if stored is not None and (stored.size != ds[name].size
                                   or not np.array_equal(stored, ds[name].values)):
            raise SweepError(f"--resume: the stored {name} axis differs from the requested one")
    if attrs.get("axes_checksum") != ds.attrs["axes_checksum"]:
        raise SweepError("--resume: the stored grid or chunking differs from the requested one")
    for key in ("mode_policy", "rtol", "t_rtol", "curvature_sign", "tau_block"):
        if attrs.get(key) != ds.attrs[key]:
            raise SweepError(f"--resume: the stored sweep used {key} = {attrs.get(key)!r}, "
                             f"this one {ds.attrs[key]!r}")
    for name in ("beta", "tau", "damping"):
        if axes[name] is None:  # the digest says the grid is the requested one: rewrite it
            g[name][:] = ds[name].values
            say(f"repaired the unreadable {name} coordinate of {path}")
    _store_arrays(g, path)  # before any change to the store
    report = StoreReport(str(path))
    _check_blocks(_Reader(group=g), report, beta, tau, damping, tau_block, load_into=ds)
    for blk in report.blocks:
        if blk.status == "damaged":
            say(f"recomputing damaged {blk.describe()}")
            g["chunk_done"][blk.h, blk.tau_start:blk.tau_stop] = False
    return g


def _write_block(arrays: dict, h: int, k: int, a: int, b: int, res: dict, checksum: int) -> None:
    """One block into the store: data (fixed order), then checksum, then done-mark; each
    zarr chunk write is atomic (zarr writes a temporary file and renames it)."""
    for name in BLOCK_VARIABLES:
        if name == "n_modes":
            arrays[name][h, a:b] = res[name]
        else:
            arrays[name][h, :, a:b] = res[name]
    fault("block-data")
    arrays["block_checksum"][h, k] = np.uint64(checksum)
    fault("block-checksum")
    arrays["chunk_done"][h, a:b] = True
    fault("block-done")


def sweep(beta, tau, damping, *, sign: int = -1, modes="converged", rtol: float = DEFAULT_RTOL,
          t_rtol: float = 1e-6, scheduler=None, client=None, output=None, overwrite: bool = False,
          resume: bool = False, tau_block: int | None = None, progress: bool | None = None,
          max_chunks: int | None = None, threads: int | None = None,
          timeout: float = DEFAULT_TIMEOUT, dashboard: str | None = None,
          on_message: Callable[[str], None] | None = None, small_grid: bool = True,
          ) -> xr.Dataset:
    """Phase diagram over the grid beta x tau x damping (beyond the paper; SI "Phase diagram").

    (:func:`sweep_arrays` takes the same arguments and returns the same content as plain
    numpy arrays, without importing xarray where the output is netCDF or none.)

    Parameters
    ----------
    beta, tau, damping : array_like
        Grid values: beta > 0, tau >= 0, H >= 0 [-] (SI eq:groups).
    modes : 'converged' | 'paper' | int
        Mode policy (see :func:`lamsa.core.shell.jump.jump`).
    rtol, t_rtol : float
        Tolerance on R for 'converged' and relative width of the T_jump bracket, in
        the ranges of :mod:`lamsa.core.limits` (RTOL_MIN..RTOL_MAX, T_RTOL_MIN..T_RTOL_MAX).
    scheduler : None | 'local' | str
        In-process, a fresh 2-worker LocalCluster bound to 127.0.0.1, or a dask
        scheduler address (``tcp://``, ``tls://`` with a dask security configuration).
    output : path, optional
        ``*.nc`` (written atomically at the end) or ``*.zarr`` (written block by block
        with checksums, resumable; docs/sweeps.md).  An existing output is refused
        unless ``overwrite`` (replaced only once the new result is complete, and only
        if lamsa wrote it) or ``resume``.
    resume : bool
        Continue an interrupted zarr sweep: complete blocks whose checksums verify are
        kept; damaged and missing ones are recomputed.
    max_chunks : int, optional
        Stop after this many chunks (used to test interruption and resume).
    threads : int, optional
        Threads per chunk for the tau columns; default: the CPU count in-process and
        1 on dask (its workers are already parallel).  Results do not depend on it.
    timeout : float
        Seconds any wait on dask.distributed may last (connecting, no worker left, the
        scheduler gone) before :class:`SweepError`; blocks already finished are kept.
    dashboard : str, optional
        ``scheduler='local'`` only: serve the dask dashboard at this address
        (e.g. ``127.0.0.1:8787``); default none.
    on_message : callable, optional
        Receives one-line notices (damaged blocks recomputed, coordinates repaired).
    small_grid : bool
        In-process, solve a small grid (:func:`small_grid_cost` under
        :data:`SMALL_GRID_COST_S`) point by point with jump(), without numba
        (:func:`solve_chunk_points`; default True); False: always the column solver.

    Returns
    -------
    xarray.Dataset
        Dimensions (damping, beta, tau); variables jumped, t_jump (NaN where no jump),
        t_jump_over_T1, efficiency_percent, margin, t_jump_error, certified, fallback,
        n_modes, chunk_done and block_checksum (damping, block).
    """
    return sweep_arrays(
        beta, tau, damping, sign=sign, modes=modes, rtol=rtol, t_rtol=t_rtol,
        scheduler=scheduler, client=client, output=output, overwrite=overwrite, resume=resume,
        tau_block=tau_block, progress=progress, max_chunks=max_chunks, threads=threads,
        timeout=timeout, dashboard=dashboard, on_message=on_message,
        small_grid=small_grid).to_dataset()


def sweep_arrays(beta, tau, damping, *, sign: int = -1, modes="converged",
                 rtol: float = DEFAULT_RTOL, t_rtol: float = 1e-6, scheduler=None, client=None,
                 output=None, overwrite: bool = False, resume: bool = False,
                 tau_block: int | None = None, progress: bool | None = None,
                 max_chunks: int | None = None, threads: int | None = None,
                 timeout: float = DEFAULT_TIMEOUT, dashboard: str | None = None,
                 on_message: Callable[[str], None] | None = None,
                 small_grid: bool = True) -> SweepArrays:
    """:func:`sweep` as plain numpy arrays (:class:`SweepArrays`; beyond the paper).

    The same arguments, computation and output file as :func:`sweep`; xarray is imported
    only for a zarr output.  ``.to_dataset()`` gives what :func:`sweep` returns.
    """
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    damping = np.atleast_1d(np.asarray(damping, dtype=float))
    for name, arr, lo in (("beta", beta, 0.0), ("tau", tau, None), ("damping", damping, None)):
        if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
            raise SweepError(f"{name}: needs a 1-D list of at least one finite value")
        if (lo is not None and np.any(arr <= lo)) or np.any(arr < 0):
            raise SweepError(f"{name}: values must be {'> 0' if lo is not None else '>= 0'}")
    from lamsa.core.limits import RTOL_MAX, RTOL_MIN, T_RTOL_MAX, T_RTOL_MIN, check_range

    try:  # the same ranges jump() enforces (lamsa.core.limits, docs/limits.md)
        rtol = check_range("rtol", rtol, RTOL_MIN, RTOL_MAX)
        t_rtol = check_range("t_rtol", t_rtol, T_RTOL_MIN, T_RTOL_MAX)
    except (TypeError, ValueError) as exc:
        raise SweepError(str(exc)) from None
    if sign not in (-1, 1):
        raise SweepError(f"sign: must be -1 or +1, got {sign!r}")
    if not (isinstance(timeout, (int, float)) and 0 < timeout <= 86400):
        raise SweepError(f"timeout: must be in (0, 86400] seconds, got {timeout!r}")
    if tau_block is None:
        tau_block = max(1, min(32, math.ceil(tau.size / 8)))
    if not (isinstance(tau_block, (int, np.integer)) and tau_block >= 1):
        raise SweepError(f"tau_block: must be an integer >= 1, got {tau_block!r}")
    tau_block = int(tau_block)
    _check_scheduler(scheduler)
    if dashboard is not None and scheduler != "local":
        raise SweepError("dashboard: only with scheduler='local'")
    path = Path(output) if output is not None else None
    kind = _check_output(path, overwrite, resume)
    if progress is None:
        progress = sys.stderr.isatty()
    say = on_message or (lambda msg: None)
    attrs = {
        "title": "lamsa phase diagram of the linear shell (SI 'Phase diagram')",
        "mode_policy": str(modes),
        "rtol": float(rtol),
        "t_rtol": float(t_rtol),
        "curvature_sign": int(sign),
        "method": "certified first passage of S(T; tau, H) per tau column "
                  "(lamsa.core.shell.sweep_kernels), fallback lamsa.core.shell.jump.jump",
        "lamsa_version": _version(),
        "tau_block": tau_block,
        "store_format": STORE_FORMAT,
        "axes_checksum": axes_checksum(beta, tau, damping, tau_block),
        "complete": 0,
    }
    func = solve_chunk
    if small_grid and scheduler is None and client is None and \
            small_grid_cost(beta, tau, damping, sign, modes, rtol,
                            stop_above=SMALL_GRID_COST_S) <= SMALL_GRID_COST_S:
        func = solve_chunk_points  # no numba (issue 20, cold start)
        attrs["method"] = ("lamsa.core.shell.jump.jump point by point (a small grid); a "
                           "chunk with a point it cannot certify as tightly: " + attrs["method"])
    grid = _skeleton(beta, tau, damping, attrs, tau_block)
    all_blocks = blocks(damping.size, tau.size, tau_block)
    group = store_at = None
    if kind == "zarr":
        import zarr

        ds = grid.to_dataset()  # the zarr layer works on the Dataset (same arrays)

        if resume and path.exists():
            group = _open_for_resume(path, ds, tau_block, say)
            store_at = path
        else:
            replace = path.exists()  # with overwrite (checked): build beside, swap at the end
            store_at = _create_store(path, ds, tau_block, move=not replace)
            group = zarr.open_group(str(store_at), mode="r+")
    arrays = _store_arrays(group, path) if group is not None else None
    values = {k: arr for k, (_, arr) in grid.data.items()}
    todo = [(h, a, b) for h, a, b in all_blocks
            if not bool(values["chunk_done"][h, a:b].all())]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    if threads is None:
        threads = (os.cpu_count() or 1) if (scheduler is None and client is None) else 1
    tasks = [(beta, tau[a:b], float(damping[h]), sign, modes, rtol, t_rtol, int(threads))
             for h, a, b in todo]
    for i, res in run_tasks(func, tasks, scheduler, client, progress, "phase diagram",
                            timeout=timeout, dashboard=dashboard,
                            lookahead=func is solve_chunk and int(threads) > 1):
        h, a, b = todo[i]
        k = a // tau_block
        checksum = block_checksum(res, h, a, b, float(damping[h]), beta, tau[a:b])
        for v in BLOCK_VARIABLES:
            if v == "n_modes":
                values[v][h, a:b] = res[v]
            else:
                values[v][h, :, a:b] = res[v]
        values["block_checksum"][h, k] = checksum
        values["chunk_done"][h, a:b] = True
        if arrays is not None:
            _write_block(arrays, h, k, a, b, res, checksum)
    complete = bool(values["chunk_done"].all())
    grid.attrs["complete"] = int(complete)
    if grid._ds is not None:
        grid._ds.attrs["complete"] = int(complete)
    if group is not None and complete:
        group.attrs["complete"] = 1  # zarr rewrites zarr.json atomically
        if store_at != path:  # --overwrite: the complete new store replaces the old one
            from lamsa.output import replace_dir

            replace_dir(store_at, path, overwrite=True)
            shutil.rmtree(store_at.parent)
    if kind == "netcdf":
        from lamsa.output import atomic_write

        atomic_write(path, grid.to_netcdf, overwrite=overwrite)
    return grid


#: the phase-diagram sweep under its result name
phase_diagram = sweep


def open_sweep(path) -> xr.Dataset:
    """Open a stored sweep (``.nc`` or ``.zarr``) into memory.

    Raises :class:`SweepError` (one line) for a store that cannot be read; use
    :func:`lamsa.store.verify` (``lamsa verify``) to find which blocks are damaged.
    """
    p = str(path)
    try:
        if p.endswith(".zarr"):
            import warnings

            with warnings.catch_warnings():  # zarr's note on foreign objects in a store
                warnings.simplefilter("ignore")
                return xr.open_zarr(p, consolidated=False).load()
        return xr.load_dataset(p)
    except FileNotFoundError:
        raise SweepError(f"{p}: no such store") from None
    except Exception as exc:
        raise SweepError(f"{p}: unreadable ({_short(exc)}); run 'lamsa verify {p}' to find "
                         "the damaged blocks") from None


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


#: jump() calls on one edge of a column the march applies to (the march left the midpoint
#: and both quarter points open: a graze within its truncation band, or an undamped release
#: too slow for its budget), after which the bisection of that edge stops at its current
#: bracket; nor is a call made beyond BISECT_JUMP_BUDGET_S modelled seconds per edge
#: (lamsa.core.shell.efficiency_cost, which costs them)
BISECT_JUMP_MAX = _ec.BISECT_JUMP_MAX


def boundary(beta, H: float, *, tau_min: float = 1e-3, tau_max: float | None = None,
             n_scan: int = 120, tol: float = 1e-4, modes="converged", sign: int = -1,
             rtol: float = DEFAULT_RTOL) -> dict:
    """Largest jumping tau for each beta and every interval of jumping tau (beyond the paper).

    Scans ``n_scan`` log-spaced tau in [tau_min, tau_max] (each scan point one column,
    all beta at once), then bisects every change of ``jumped`` to relative width
    ``tol``; a bisection point the compiled march cannot settle (a graze within its
    truncation band) is replaced by the quarter points of the bracket and, where all
    three are open, the midpoint is asked of :func:`lamsa.core.shell.jump.jump`.  After
    ``BISECT_JUMP_MAX`` jump() calls on one edge (or ``BISECT_JUMP_BUDGET_S`` modelled
    seconds of them), its bisection stops at the current bracket
    (``edge_width`` reports it): near an undamped
    boundary at large beta (tau ~ 1e3) every point is open and jump() spends 10-15 s on
    each (fuzz finding, issue 17: > 100 s with no answer).  Over-damped columns (the
    march does not apply) bisect with jump() to ``tol``.  Intervals
    narrower than the scan spacing can be missed (the spacing is reported).  Compare with
    SI eq:tauboundary, tau = 24 beta/pi^3.

    Returns
    -------
    dict
        ``beta``, ``tau_boundary`` (upper end of the highest jumping interval, NaN if
        none), ``intervals`` (per beta a list of [tau_lo, tau_hi]; tau_lo = tau_min when
        the shell jumps at tau_min), ``tau_asymptotic`` (24 beta/pi^3), ``tolerance``,
        ``scan_ratio`` (ratio of successive scan points), ``damping``, ``edge_width``
        (per beta the largest relative width hi/lo - 1 of its edges' final brackets, <=
        ``tol`` unless the march could not resolve an edge further, and the open ends of
        the scan; None without edges), ``undetermined`` (per beta: no scan point decided).
    """
    from lamsa.core import limits
    from lamsa.core.shell.asymptotics import tau_boundary as tau_asym
    from lamsa.core.shell.sweep_kernels import solve_column

    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    tol = limits.check_range("tol", tol, limits.BOUNDARY_TOL_MIN, limits.BOUNDARY_TOL_MAX)
    tau_min = limits.check_range("tau_min", tau_min, limits.TAU_MIN, limits.TAU_MAX)
    if tau_max is None:
        # the scan never leaves the model's tau range (large beta: refused below, boundary
        # reported as not reached)
        tau_max = min(3.0 * max(float(tau_asym(beta.max())), 0.3), limits.TAU_MAX)
    tau_max = limits.check_range("tau_max", tau_max, tau_min, limits.TAU_MAX)

    def jumped_at(tau, betas):
        return solve_column(float(tau), float(H), betas, sign, modes, rtol=rtol).jumped

    # the compiled march settles a point in milliseconds; what it leaves open (a graze
    # within its truncation band) jump() settles in seconds (H = 0: ~1e5 evaluations of
    # the undamped series, often still uncertified).  Such a graze is a single tau right
    # at the boundary, so the bisection steps to another point of its bracket instead
    # (docs/phase.md, "Boundary bisection"); jump() only where three points are all open
    kernel_only = H * H / 4.0 < math.pi**4  # over-damped: the march never applies

    def decided_at(tau, b):
        c = solve_column(float(tau), float(H), np.array([b]), sign, modes, rtol=rtol,
                         _finish=False)
        return None if c.fallback[0] else bool(c.jumped[0])

    def bisect_step(lo, hi, b, opened):
        """(tau, outcome) of the next point of the bracket, or None: the march resolves
        no further within its budget (``opened``: the jump() calls of this edge and
        their modelled seconds)."""
        for w in ((0.5, 0.25, 0.75) if kernel_only else ()):
            # (the midpoint as before, so a bracket the march settles bisects bit for bit)
            mid = math.sqrt(lo * hi) if w == 0.5 else lo ** (1.0 - w) * hi**w
            out = decided_at(mid, b)
            if out is not None:
                return mid, out
        mid = math.sqrt(lo * hi)
        if kernel_only:
            opened[0] += 1
            opened[1] += _ec.bisect_jump_cost(mid, H, rtol, modes)
            if opened[0] > BISECT_JUMP_MAX or opened[1] > _ec.BISECT_JUMP_BUDGET_S:
                return None
        return mid, bool(jumped_at(mid, np.array([b]))[0])

    def scan_at(tau, end):
        """(jumped, decided) of every beta at tau: where the march applies, the points it
        leaves open inside the scan are not handed to jump() (near an undamped boundary at
        large beta each took 2-15 s: `boundary --damping 0 --beta 3017 --n-scan 40` ran
        > 150 s); the edges are then bracketed by the decided points around them (bisected
        as above).  The two ends of the scan (``end``) are always decided."""
        if kernel_only and not end:
            c = solve_column(float(tau), float(H), beta, sign, modes, rtol=rtol, _finish=False)
            return c.jumped & ~c.fallback, ~c.fallback
        return jumped_at(tau, beta), np.ones(beta.size, bool)

    while True:
        grid = np.geomspace(tau_min, tau_max, n_scan)
        cols = [scan_at(t, k in (0, n_scan - 1)) for k, t in enumerate(grid)]
        J = np.stack([c[0] for c in cols], axis=1)  # (beta, tau)
        D = np.stack([c[1] for c in cols], axis=1)  # decided
        # re-scan while the shell still jumps at the top (or the top is open)
        if not (J[:, -1] | ~D[:, -1]).any() or tau_max >= limits.TAU_MAX:
            break
        tau_max = min(4.0 * tau_max, limits.TAU_MAX)
    intervals, top, widths, undetermined = [], [], [], []
    for i, b in enumerate(beta):
        row = J[i]
        idx = np.flatnonzero(D[i])  # the decided scan points
        undetermined.append(bool(idx.size == 0))
        if idx.size == 0:
            intervals.append([])
            top.append(math.nan)
            widths.append(None)
            continue
        edges = []
        for k1, k2 in zip(idx[:-1], idx[1:]):
            if row[k1] != row[k2]:
                lo, hi = grid[k1], grid[k2]
                j_lo = row[k1]
                opened = [0, 0.0]
                while hi - lo > tol * lo:
                    step = bisect_step(lo, hi, b, opened)
                    if step is None:
                        break
                    mid, out = step
                    if out == j_lo:
                        lo = mid
                    else:
                        hi = mid
                edges.append((lo, hi, bool(j_lo)))
        # open ends of the scan are unresolved regions, as an edge's bracket is
        spans = [float(h / lo_ - 1.0) for lo_, h, _ in edges]
        if idx[0] > 0:
            spans.append(float(grid[idx[0]] / grid[0] - 1.0))
        if idx[-1] < n_scan - 1:
            spans.append(float(grid[-1] / grid[idx[-1]] - 1.0))
        widths.append(max(spans) if spans else None)
        ivs = []
        start = float(grid[idx[0]]) if row[idx[0]] else None
        for lo, hi, was_jumping in edges:
            if was_jumping:
                ivs.append([start, float(lo)])
                start = None
            else:
                start = float(hi)
        if start is not None:
            ivs.append([start, float(grid[idx[-1]])])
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
        "edge_width": widths,
        "undetermined": undetermined,
    }


def efficiency_curve_columns(beta: float, H: float, tau, *, sign: int = -1, modes="converged",
                             rtol: float = DEFAULT_RTOL, **kwargs):
    """Efficiency against tau with the column solver (beyond the paper; SI "Efficiency of jumping").

    :func:`lamsa.core.shell.efficiency.efficiency_curve` (adaptive refinement, the
    same criteria and keyword arguments) with each point solved by
    :func:`lamsa.core.shell.sweep_kernels.solve_column` for the single beta (the
    certified first passage of the sweeps, ~100x faster than ``jump()`` per point):
    :func:`lamsa.core.shell.efficiency_columns.efficiency_curves` for one beta.

    Returns
    -------
    lamsa.core.shell.efficiency.EfficiencyCurve
    """
    from lamsa.core.shell.efficiency_columns import efficiency_curves

    return efficiency_curves([float(beta)], H, tau, sign=sign, modes=modes, rtol=rtol,
                             **kwargs)[0]
