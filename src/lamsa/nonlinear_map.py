"""Maps of the fully non-linear rod over (K, tau), against the linear theory (beyond the paper).

``lamsa phase --model nonlinear``: every point is :func:`lamsa.core.rod.nonlinear_jump`
to lift-off (no flight) at (K, beta, tau, H), compared with the linear shell of the paper
(SI eq:R, the certified column solver of the phase diagrams) at the same (beta, tau, H).

Work shared along the map (docs/nonlinear.md "Maps over (K, tau)"):

* the latched state depends on (K, beta, N) only, not on tau or H: it is solved once per
  K row (with the N/2, N/4, N/8 states of the error estimate) and handed to every tau of
  the row (``latched=``); the runs are bit-identical to the per-point path;
* the energy ledger is not kept (``ledger=False``: ~10-20 % of a step, not a map variable);
* the linear reference is one column solve per tau (every K shares it);
* rows run on a thread pool (the rod kernel releases the GIL) or on dask workers.

A ``.zarr`` output is written row by row as the linear phase store is block by block
(data, then a 64-bit BLAKE2b checksum, then a done-mark; ``resume=True`` keeps the rows
whose checksums verify and recomputes the rest); ``.nc`` is written atomically at the end.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import sys
from pathlib import Path
from typing import Callable

import numpy as np
import xarray as xr

from lamsa.core.shell.jump import DEFAULT_RTOL

__all__ = ["nonlinear_map", "solve_row", "linear_reference", "MAP_VARIABLES", "MAP_FORMAT"]

#: per-point variables of a row, in the order they are written and hashed
ROW_VARIABLES = ("jumped", "t_jump", "t_jump_over_T1", "efficiency_percent", "margin",
                 "t_jump_error", "certified", "efficiency_error", "takeoff_velocity", "status",
                 "linear_error_percent")
#: every (curvature, tau) variable of the map
MAP_VARIABLES = ROW_VARIABLES
#: version of the map store layout (attribute ``store_format``)
MAP_FORMAT = 1
_BOOL = ("jumped", "certified")
_INT = ("status",)

_DESCRIPTIONS = {
    "jumped": "an end reaction of the rod reaches 0 before t_max = 5 + 20 tau",
    "t_jump": "lift-off time T_jump of the rod [-], NaN where it does not jump",
    "t_jump_over_T1": "T_jump/T1, T1 = 2 pi/omega_1 of the linear shell (as lamsa phase)",
    "efficiency_percent": "100 (V^2/2)/E0 of the rod [%] (SI 'Efficiency of jumping')",
    "margin": "lift-off certificate margin of the rod divided by K (the paper's force "
              "units, as the linear margin): > 0 certified",
    "t_jump_error": "error estimate of t_jump (first-order Richardson envelope over N/8..N, "
                    "lamsa.core.rod.richardson_error; NaN without --error-estimate)",
    "certified": "lift-off certified: no earlier zero of the sampled reaction skipped",
    "efficiency_error": "error estimate of efficiency_percent [% points] (as t_jump_error)",
    "takeoff_velocity": "take-off velocity of the rod in the paper's units l^2|kappa0|/t0",
    "status": "0 lift-off, 1 no lift-off before t_max, -1 solver failure, -2 no latched state",
    "linear_error_percent": "100 (efficiency - efficiency_linear)/efficiency_linear: relative "
                            "difference of the rod's efficiency from the linear shell's at the "
                            "same (beta, tau, H) [%]; NaN where the linear shell does not jump",
    "efficiency_linear_percent": "efficiency of the linear shell at (beta, tau, H) [%]",
    "t_jump_linear": "T_jump of the linear shell at (beta, tau, H) [-]",
    "jumped_linear": "the linear shell jumps at (beta, tau, H)",
    "n_modes": "modes of the linear reference (lamsa phase's n_modes)",
    "fallback": "linear reference re-solved with lamsa.core.shell.jump.jump (lamsa phase's "
                "fallback)",
    "row_done": "done-mark: this K row and its checksum are written",
    "row_checksum": "64-bit BLAKE2b digest of the row (0: not written)",
}


def linear_reference(beta: float, tau, H: float, modes="converged",
                     rtol: float = DEFAULT_RTOL) -> dict:
    """The linear shell (SI eq:R) at (beta, tau_j, H) for every tau: one column solve each.

    Arrays over tau: ``efficiency_linear_percent``, ``t_jump_linear``, ``jumped_linear``,
    ``n_modes``, ``fallback``.
    """
    from lamsa.core.shell.sweep_kernels import solve_column

    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    b = np.array([float(beta)])
    out = {"efficiency_linear_percent": np.zeros(tau.size), "t_jump_linear": np.full(tau.size,
           np.nan), "jumped_linear": np.zeros(tau.size, bool),
           "n_modes": np.zeros(tau.size, np.int64), "fallback": np.zeros(tau.size, bool)}
    for j, t in enumerate(tau):
        c = solve_column(float(t), float(H), b, -1, modes, rtol=rtol)
        out["efficiency_linear_percent"][j] = c.efficiency_percent[0]
        out["t_jump_linear"][j] = c.t_jump[0]
        out["jumped_linear"][j] = c.jumped[0]
        out["n_modes"][j] = c.n_modes
        out["fallback"][j] = c.fallback[0]
    return out


def _empty_row(n: int) -> dict:
    return {"jumped": np.zeros(n, bool), "t_jump": np.full(n, np.nan),
            "t_jump_over_T1": np.full(n, np.nan), "efficiency_percent": np.zeros(n),
            "margin": np.full(n, np.nan), "t_jump_error": np.full(n, np.nan),
            "certified": np.zeros(n, bool), "efficiency_error": np.full(n, np.nan),
            "takeoff_velocity": np.full(n, np.nan), "status": np.zeros(n, np.int64),
            "linear_error_percent": np.full(n, np.nan)}


def solve_row(K: float, beta: float, tau, H: float, protocol: str = "exponential",
              n_segments: int = 64, error_estimate: bool = True, eff_linear=None) -> dict:
    """One K row of the map: :func:`lamsa.core.rod.nonlinear_jump` (no flight) at every tau,
    the latched states solved once for the row.  Module level and picklable (dask).

    ``eff_linear`` (array over tau, optional): the linear efficiency, for
    ``linear_error_percent``.  Returns arrays over tau (:data:`ROW_VARIABLES`).
    """
    from lamsa.core.rod import latched_states, nonlinear_jump

    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    out = _empty_row(tau.size)
    try:
        states = latched_states(K, beta, n_segments, error_estimate=error_estimate)
    except RuntimeError:  # no latched equilibrium at this (K, beta): the whole row
        out["status"][:] = -2
        out["efficiency_percent"][:] = np.nan
        return out
    w1 = math.sqrt(max(math.pi**4 - 0.25 * float(H) ** 2, 0.0))
    for j, t in enumerate(tau):
        r = nonlinear_jump(K, beta, float(t), H, protocol=protocol, n_segments=n_segments,
                           flight=False, error_estimate=error_estimate, latched=states,
                           ledger=False)
        out["jumped"][j] = r.jumped
        out["t_jump"][j] = r.t_jump
        out["t_jump_over_T1"][j] = r.t_jump * w1 / (2 * math.pi) if w1 > 0 else np.nan
        out["efficiency_percent"][j] = r.efficiency_percent
        out["margin"][j] = r.liftoff_margin / K
        out["t_jump_error"][j] = r.t_jump_error
        out["certified"][j] = r.liftoff_certified
        out["efficiency_error"][j] = r.efficiency_error
        out["takeoff_velocity"][j] = r.takeoff_velocity
        out["status"][j] = r.status
    if eff_linear is not None:
        out["linear_error_percent"] = _linear_error(out["efficiency_percent"], out["status"],
                                                    np.asarray(eff_linear, dtype=float))
    return out


def _linear_error(eff, status, eff_lin):
    """100 (eff - eff_lin)/eff_lin where the linear shell jumps (eff_lin > 0) and the rod's
    answer exists (status 0 or 1: a rod that does not jump has efficiency 0, -100 %)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        e = 100.0 * (eff - eff_lin) / eff_lin
    return np.where((eff_lin > 0) & ((status == 0) | (status == 1)), e, np.nan)


def _row_checksum(row: dict, k: int, K: float, tau) -> int:
    d = hashlib.blake2b(digest_size=8)
    d.update(json.dumps([MAP_FORMAT, int(k)]).encode())
    d.update(np.float64(K).tobytes())
    d.update(np.ascontiguousarray(np.asarray(tau, np.float64)).tobytes())
    for name in ROW_VARIABLES:
        v = np.ascontiguousarray(np.asarray(row[name], dtype=_dtype(name)))
        d.update(f"{name}:{v.dtype.str}:{v.shape}".encode())
        d.update(v.tobytes())
    return int.from_bytes(d.digest(), "little") or 1


def _dtype(name):
    return np.dtype(bool) if name in _BOOL else np.dtype(np.int64) if name in _INT \
        else np.dtype(np.float64)


def _settings_checksum(K, tau, attrs) -> str:
    d = hashlib.blake2b(digest_size=16)
    for a in (K, tau):
        a = np.ascontiguousarray(np.asarray(a, np.float64))
        d.update(str(a.shape).encode())
        d.update(a.tobytes())
    d.update(json.dumps({k: attrs[k] for k in _SETTINGS}, sort_keys=True).encode())
    return d.hexdigest()


_SETTINGS = ("beta", "damping", "protocol", "n_segments", "error_estimate", "mode_policy",
             "rtol")


def _skeleton(K, tau, attrs, lin) -> xr.Dataset:
    dims = ("curvature", "tau")
    shape = (K.size, tau.size)
    row = _empty_row(0)
    data = {}
    for name in ROW_VARIABLES:
        dt = row[name].dtype
        fill = False if dt.kind == "b" else 0 if dt.kind == "i" else np.nan
        data[name] = (dims, np.full(shape, fill, dtype=dt))
    data["efficiency_percent"] = (dims, np.full(shape, np.nan))
    for name in ("efficiency_linear_percent", "t_jump_linear", "jumped_linear", "n_modes",
                 "fallback"):
        data[name] = (("tau",), lin[name])
    data["row_done"] = (("curvature",), np.zeros(K.size, bool))
    data["row_checksum"] = (("curvature",), np.zeros(K.size, np.uint64))
    ds = xr.Dataset(data, coords={"curvature": K, "tau": tau}, attrs=attrs)
    ds["curvature"].attrs["description"] = "K = l |kappa0| [-]"
    for k, v in _DESCRIPTIONS.items():
        if k in ds:
            ds[k].attrs["description"] = v
    return ds


def verify_rows(g, report):
    """:func:`lamsa.store.verify` for a map store: each K row complete (done-mark, checksum
    and data agree), damaged or missing; appended to ``report`` (a StoreReport)."""
    from dataclasses import dataclass

    from lamsa.store import BlockStatus

    @dataclass(frozen=True)
    class RowStatus(BlockStatus):
        def describe(self) -> str:
            text = f"row K={self.damping:g} (curvature index {self.h}), all {self.tau_stop} tau"
            return f"{text}: {self.reason}" if self.reason else text

    attrs = dict(g.attrs)
    if attrs.get("map_format") != MAP_FORMAT:
        report.problems.append(f"map store format {attrs.get('map_format')!r}, this lamsa "
                               f"reads {MAP_FORMAT}; recompute it with --overwrite")
        return report
    try:
        K = np.asarray(g["curvature"][:], float)
        tau = np.asarray(g["tau"][:], float)
        done = np.asarray(g["row_done"][:], bool)
        sums = np.asarray(g["row_checksum"][:], np.uint64)
    except Exception as exc:
        report.problems.append(f"coordinates or done-marks unreadable ({type(exc).__name__})")
        return report
    check = dict(attrs, **{k: attrs.get(k) for k in _SETTINGS})
    if attrs.get("settings_checksum") != _settings_checksum(K, tau, check):
        report.problems.append("coordinates or settings damaged (they do not match the stored "
                               "settings_checksum)")
        return report
    for k in range(K.size):
        status, reason = "missing", ""
        if done[k]:
            try:
                row = {n: np.asarray(g[n][k, :]) for n in ROW_VARIABLES}
                ok = int(sums[k]) != 0 and _row_checksum(row, k, float(K[k]), tau) == int(sums[k])
                status, reason = ("complete", "") if ok else ("damaged", "checksum mismatch")
            except Exception as exc:
                status, reason = "damaged", f"unreadable ({type(exc).__name__})"
        report.blocks.append(RowStatus(k, 0, int(tau.size), float(K[k]), float(tau[0]),
                                       float(tau[-1]), status, reason))
    return report


def _open_resume(path: Path, ds: xr.Dataset, say, SweepError):
    import zarr

    try:
        g = zarr.open_group(str(path), mode="r+")
        stored = dict(g.attrs)
    except Exception as exc:
        raise SweepError(f"--resume: {path}: unreadable store ({type(exc).__name__})") from None
    if stored.get("map_format") != MAP_FORMAT or "settings_checksum" not in stored:
        raise SweepError(f"--resume: {path} is not a lamsa non-linear map store")
    if stored["settings_checksum"] != ds.attrs["settings_checksum"]:
        diff = [k for k in _SETTINGS if stored.get(k) != ds.attrs[k]]
        what = f"{diff[0]} = {stored.get(diff[0])!r}, this one {ds.attrs[diff[0]]!r}" if diff \
            else "a different curvature or tau axis"
        raise SweepError(f"--resume: the stored map used {what}")
    done = np.asarray(g["row_done"][:], bool)
    sums = np.asarray(g["row_checksum"][:], np.uint64)
    tau = ds["tau"].values
    for k in np.flatnonzero(done):
        try:
            row = {n: np.asarray(g[n][k, :]) for n in ROW_VARIABLES}
            ok = int(sums[k]) != 0 and _row_checksum(row, k, float(ds["curvature"][k]), tau) \
                == int(sums[k])
        except Exception:
            ok = False
        if not ok:
            say(f"recomputing damaged row K = {float(ds['curvature'][k]):g} (index {k})")
            g["row_done"][k] = False
            continue
        for n in ROW_VARIABLES:
            ds[n].values[k, :] = row[n]
        ds["row_checksum"].values[k] = sums[k]
        ds["row_done"].values[k] = True
    return g


def nonlinear_map(curvature, tau, *, beta: float, H: float = 0.0,
                  protocol: str = "exponential", n_segments: int = 64,
                  error_estimate: bool = True, modes="converged", rtol: float = DEFAULT_RTOL,
                  scheduler=None, client=None, output=None, overwrite: bool = False,
                  resume: bool = False, progress: bool | None = None,
                  threads: int | None = None, max_rows: int | None = None,
                  timeout: float | None = None, dashboard: str | None = None,
                  on_message: Callable[[str], None] | None = None) -> xr.Dataset:
    """Map of the non-linear rod over curvature K x tau at one (beta, H) (beyond the paper).

    Parameters
    ----------
    curvature : array_like
        K = l |kappa0| values in (0, 2 pi) [-].
    tau : array_like
        Release times [-] (exponential protocol: > 0).
    beta, H : float
        Elastogravity number and drag (SI eq:groups).
    n_segments : int
        Rod segments N (even; with ``error_estimate`` divisible by 16 and >= 32).
    error_estimate : bool
        Also fill t_jump_error and efficiency_error (N/2, N/4, N/8 runs, ~15 % more work).
    modes, rtol : linear reference (as :func:`lamsa.sweep.sweep`).
    scheduler, client, timeout, dashboard : as :func:`lamsa.sweep.sweep` (rows are the tasks).
    output, overwrite, resume : ``.nc`` (atomic at the end) or ``.zarr`` (row by row,
        resumable), as :func:`lamsa.sweep.sweep`.
    threads : int, optional
        In-process rows solved at once (default: the CPU count); results do not depend on it.
    max_rows : int, optional
        Stop after this many rows (tests of interruption and resume).

    Returns
    -------
    xarray.Dataset
        Dimensions (curvature, tau): :data:`MAP_VARIABLES`; over tau the linear reference
        (efficiency_linear_percent, t_jump_linear, jumped_linear, n_modes, fallback); over
        curvature row_done and row_checksum.
    """
    from lamsa.core.rod import ERROR_LEVELS
    from lamsa.sweep import (
        DEFAULT_TIMEOUT,
        SweepError,
        _check_output,
        _check_scheduler,
        run_tasks,
    )

    K = np.atleast_1d(np.asarray(curvature, dtype=float))
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    for name, arr in (("curvature", K), ("tau", tau)):
        if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
            raise SweepError(f"{name}: needs a 1-D list of at least one finite value")
        if np.any(arr <= 0):
            raise SweepError(f"{name}: values must be > 0")
    if np.any(K >= 2 * math.pi):
        raise SweepError("curvature: values must be < 2 pi (a non-closed arch)")
    n = int(n_segments)
    top = 2 ** (ERROR_LEVELS - 1)
    if n < 4 or n % 2:
        raise SweepError(f"n_segments: must be even and >= 4, got {n_segments!r}")
    if error_estimate and (n % (2 * top) or n // top < 4):
        raise SweepError(f"n_segments: the error estimate needs N divisible by {2 * top} and "
                         f">= {4 * top}, got {n}")
    timeout = DEFAULT_TIMEOUT if timeout is None else timeout
    _check_scheduler(scheduler)
    path = Path(output) if output is not None else None
    kind = _check_output(path, overwrite, resume)
    if progress is None:
        progress = sys.stderr.isatty()
    say = on_message or (lambda msg: None)
    from lamsa.sweep import _version

    attrs = {
        "title": "lamsa map of the non-linear rod over (K, tau) against the linear shell",
        "model": "nonlinear",
        "beta": float(beta), "damping": float(H), "protocol": str(protocol),
        "n_segments": n, "error_estimate": int(bool(error_estimate)),
        "mode_policy": str(modes), "rtol": float(rtol),
        "method": "lamsa.core.rod.nonlinear_jump to lift-off per point, latched states "
                  "shared along tau; linear reference lamsa.core.shell.sweep_kernels",
        "lamsa_version": _version(), "map_format": MAP_FORMAT, "complete": 0,
    }
    attrs["settings_checksum"] = _settings_checksum(K, tau, attrs)
    lin = linear_reference(beta, tau, H, modes, rtol)
    ds = _skeleton(K, tau, attrs, lin)
    group = store_at = None
    if kind == "zarr":
        import zarr

        from lamsa.output import mark_dir, new_output_dir

        if resume and path.exists():
            group = _open_resume(path, ds, say, SweepError)
            store_at = path
        else:
            outer = new_output_dir(path, "new")
            inner = outer / "store.zarr"
            enc = {v: {"chunks": (1, tau.size)} for v in ROW_VARIABLES}
            ds.to_zarr(inner, mode="w-", encoding=enc, consolidated=False)
            mark_dir(inner, kind="lamsa non-linear map store", store_format=MAP_FORMAT)
            if path.exists():
                store_at = inner
            else:
                os.rename(inner, path)
                shutil.rmtree(outer)
                store_at = path
            group = zarr.open_group(str(store_at), mode="r+")
    todo = [k for k in range(K.size) if not ds["row_done"].values[k]]
    if max_rows is not None:
        todo = todo[:max_rows]
    eff_lin = lin["efficiency_linear_percent"]
    tasks = [(float(K[k]), float(beta), tau, float(H), str(protocol), n, bool(error_estimate),
              eff_lin) for k in todo]

    def accept(i, row):
        k = todo[i]
        cs = _row_checksum(row, k, float(K[k]), tau)
        for v in ROW_VARIABLES:
            ds[v].values[k, :] = row[v]
        ds["row_checksum"].values[k] = cs
        ds["row_done"].values[k] = True
        if group is not None:
            for v in ROW_VARIABLES:
                group[v][k, :] = np.asarray(row[v], dtype=_dtype(v))
            group["row_checksum"][k] = np.uint64(cs)
            group["row_done"][k] = True

    if scheduler is None and client is None:
        from concurrent.futures import ThreadPoolExecutor, as_completed

        threads = int(threads or os.cpu_count() or 1)
        from lamsa.sweep import _Progress

        bar = (_Progress(len(tasks), f"non-linear map, {tau.size} tau per K row") if progress
               else None)
        try:
            with ThreadPoolExecutor(max_workers=max(1, threads),
                                    thread_name_prefix="lamsa-nlmap") as pool:
                futs = {pool.submit(solve_row, *t): i for i, t in enumerate(tasks)}
                try:
                    for f in as_completed(futs):
                        accept(futs[f], f.result())
                        if bar:
                            bar.advance()
                except BaseException:
                    for f in futs:
                        f.cancel()
                    raise
        finally:
            if bar:
                bar.close()
    else:
        for i, row in run_tasks(solve_row, tasks, scheduler, client, progress,
                                "non-linear map (K rows)", timeout=timeout,
                                dashboard=dashboard):
            accept(i, row)
    complete = bool(ds["row_done"].values.all())
    ds.attrs["complete"] = int(complete)
    if group is not None and complete:
        group.attrs["complete"] = 1
        if store_at != path:
            from lamsa.output import replace_dir

            replace_dir(store_at, path, overwrite=True)
            shutil.rmtree(store_at.parent)
    if kind == "netcdf":
        from lamsa.output import atomic_write

        atomic_write(path, lambda tmp: ds.to_netcdf(tmp), overwrite=overwrite)
    return ds
