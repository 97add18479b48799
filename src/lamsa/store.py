"""Sweep stores: blocks, checksums, done-marks and verification (beyond the paper: data safety).

A sweep (:func:`lamsa.sweep.sweep`) is cut into *blocks*: one damping H and a run of
``tau_block`` tau values, every beta.  In a ``.zarr`` store each block is exactly one
zarr chunk of every variable, written in this order, each step only after the one
before is on disk:

1. the data variables :data:`BLOCK_VARIABLES` (fixed order, not the dataset's);
2. ``block_checksum[h, k]``: a 64-bit BLAKE2b digest of those values, of the block's
   position and of its coordinates (:func:`block_checksum`);
3. the done-mark ``chunk_done[h, a:b] = True``.

A block is *complete* when its done-mark is set, its checksum is present and the
data read back from disk hash to it; *missing* when its done-mark is not set
(never computed, or interrupted before step 3); *damaged* otherwise (unreadable
chunk, checksum mismatch, a done-mark without checksum).  ``--resume`` keeps the
complete blocks and recomputes the others; :func:`verify` reports them.  The format
is described in docs/sweeps.md.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["BLOCK_VARIABLES", "STORE_FORMAT", "blocks", "block_checksum", "axes_checksum",
           "BlockStatus", "StoreReport", "verify", "StoreError"]

#: the data variables of a block, in the order they are written and hashed
BLOCK_VARIABLES = ("jumped", "t_jump", "t_jump_over_T1", "efficiency_percent", "margin",
                   "t_jump_error", "certified", "fallback", "n_modes")
#: version of the store layout (attribute ``store_format``)
STORE_FORMAT = 1
#: dtype of every block variable as stored
DTYPES = {"jumped": np.dtype(bool), "certified": np.dtype(bool), "fallback": np.dtype(bool),
          "n_modes": np.dtype(np.int64)}


class StoreError(ValueError):
    """A store that cannot be read or resumed (one line, names the store)."""


def blocks(n_damping: int, n_tau: int, tau_block: int) -> list[tuple[int, int, int]]:
    """The blocks (h, a, b) of a sweep: damping index h, tau indices a:b."""
    return [(h, a, min(a + tau_block, n_tau)) for h in range(n_damping)
            for a in range(0, n_tau, tau_block)]


def _dtype(name: str) -> np.dtype:
    return DTYPES.get(name, np.dtype(np.float64))


def block_checksum(values: dict, h: int, a: int, b: int, damping: float, beta, tau) -> int:
    """64-bit BLAKE2b digest of one block: its position, coordinates and the values of
    :data:`BLOCK_VARIABLES` (3-D variables as (beta, b - a), ``n_modes`` as (b - a,)),
    in their stored dtypes.  Never 0 (0 means "no checksum")."""
    d = hashlib.blake2b(digest_size=8)
    d.update(json.dumps([STORE_FORMAT, int(h), int(a), int(b)]).encode())
    for arr in (np.float64(damping), np.asarray(beta, np.float64), np.asarray(tau, np.float64)):
        d.update(np.ascontiguousarray(arr).tobytes())
    for name in BLOCK_VARIABLES:
        v = np.ascontiguousarray(np.asarray(values[name], dtype=_dtype(name)))
        d.update(f"{name}:{v.dtype.str}:{v.shape}".encode())
        d.update(v.tobytes())
    return int.from_bytes(d.digest(), "little") or 1


def axes_checksum(beta, tau, damping, tau_block: int) -> str:
    """Hex digest of the grid and blocking of a sweep (attribute ``axes_checksum``)."""
    d = hashlib.blake2b(digest_size=16)
    for arr in (beta, tau, damping):
        a = np.ascontiguousarray(np.asarray(arr, np.float64))
        d.update(str(a.shape).encode())
        d.update(a.tobytes())
    d.update(str(int(tau_block)).encode())
    return d.hexdigest()


def fault(point: str) -> None:
    """Fault injection for the test suite: ``LAMSA_FAULT_KILL=POINT:N`` sends SIGKILL to
    this process at the N-th time it passes ``point`` (create, block-data,
    block-checksum, block-done).  Without the variable this does nothing."""
    spec = os.environ.get("LAMSA_FAULT_KILL")
    if not spec:
        return
    name, _, n = spec.partition(":")
    if name != point:
        return
    _FAULT_COUNT[point] = _FAULT_COUNT.get(point, 0) + 1
    if _FAULT_COUNT[point] >= int(n or 1):
        os.kill(os.getpid(), signal.SIGKILL)


_FAULT_COUNT: dict[str, int] = {}


@dataclass(frozen=True)
class BlockStatus:
    """State of one block: ``status`` is 'complete', 'damaged' or 'missing'."""

    h: int
    tau_start: int
    tau_stop: int
    damping: float
    tau_first: float
    tau_last: float
    status: str
    reason: str = ""

    def describe(self) -> str:
        text = (f"block H={self.damping:g} (damping index {self.h}), tau[{self.tau_start}:"
                f"{self.tau_stop}] = {self.tau_first:g}..{self.tau_last:g}")
        return f"{text}: {self.reason}" if self.reason else text

    def as_dict(self) -> dict:
        return {"damping_index": self.h, "tau_start": self.tau_start, "tau_stop": self.tau_stop,
                "damping": self.damping, "tau_first": self.tau_first,
                "tau_last": self.tau_last, "status": self.status, "reason": self.reason}


@dataclass
class StoreReport:
    """Result of :func:`verify`: every block's status and store-level problems."""

    path: str
    blocks: list = field(default_factory=list)
    problems: list = field(default_factory=list)

    def count(self, status: str) -> int:
        return sum(b.status == status for b in self.blocks)

    @property
    def intact(self) -> bool:
        """True only if there is no store-level problem and every block is complete."""
        return not self.problems and bool(self.blocks) and all(
            b.status == "complete" for b in self.blocks)

    def as_dict(self) -> dict:
        return {"store": self.path, "intact": self.intact, "n_blocks": len(self.blocks),
                "n_complete": self.count("complete"), "n_damaged": self.count("damaged"),
                "n_missing": self.count("missing"), "problems": list(self.problems),
                "blocks": [b.as_dict() for b in self.blocks]}


def _short(exc: BaseException) -> str:
    msg = " ".join(str(exc).split())
    if len(msg) > 120:
        msg = msg[:117] + "..."
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__


class _Reader:
    """Block-wise access to a stored sweep (zarr group or an in-memory Dataset)."""

    def __init__(self, group=None, dataset=None):
        self.g, self.ds = group, dataset
        self._arrays: dict = {}

    def get(self, name, *index):
        if self.g is not None:
            arr = self._arrays.get(name)
            if arr is None:
                arr = self._arrays[name] = self.g[name]
            return np.asarray(arr[index])
        return np.asarray(self.ds[name].values[index])


def block_state(reader: _Reader, h, k, a, b, damping, beta, tau, *,
                load_into=None) -> tuple[str, str]:
    """(status, reason) of one block; with ``load_into`` (an in-memory Dataset) the
    values of a complete block are copied into it."""
    try:
        done = reader.get("chunk_done", h, slice(a, b))
    except Exception as exc:  # any decoding error of a damaged chunk
        return "damaged", f"done-mark unreadable ({_short(exc)})"
    try:
        stored = int(reader.get("block_checksum", h, k))
    except Exception as exc:
        return ("missing", "") if not done.any() else (
            "damaged", f"checksum unreadable ({_short(exc)})")
    if not done.any():
        return "missing", ""
    if not done.all():
        return "damaged", "done-mark set on part of the block only"
    if stored == 0:
        return "damaged", "done-mark without checksum"
    values = {}
    for name in BLOCK_VARIABLES:
        try:
            if name == "n_modes":
                values[name] = reader.get(name, h, slice(a, b))
            else:
                values[name] = reader.get(name, h, slice(None), slice(a, b))
        except Exception as exc:
            return "damaged", f"{name}: chunk unreadable ({_short(exc)})"
    if block_checksum(values, h, a, b, damping, beta, tau[a:b]) != stored:
        return "damaged", "checksum mismatch (data changed after it was written)"
    if load_into is not None:
        for name in BLOCK_VARIABLES:
            if name == "n_modes":
                load_into[name].values[h, a:b] = values[name]
            else:
                load_into[name].values[h, :, a:b] = values[name]
        load_into["block_checksum"].values[h, k] = stored
        load_into["chunk_done"].values[h, a:b] = True
    return "complete", ""


def _leftover(path: Path) -> Path | None:
    tmp = path.absolute().parent / f".{path.name}.lamsa-new"
    return tmp if tmp.exists() else None


def open_group(path):
    """The zarr group of a lamsa store, read-only; :class:`StoreError` if it is not one."""
    import zarr

    from lamsa.output import is_lamsa_dir

    p = Path(path)
    if not p.is_dir():
        raise StoreError(f"{p}: no such store")
    if not is_lamsa_dir(p):
        raise StoreError(f"{p}: not a lamsa store (no .lamsa-store marker)")
    try:
        return zarr.open_group(str(p), mode="r")
    except Exception as exc:
        raise StoreError(f"{p}: store metadata unreadable ({_short(exc)})") from None


def read_axes(g, path) -> dict:
    """Grid, blocking and attributes of a store; :class:`StoreError` when unreadable."""
    attrs = dict(g.attrs)
    if attrs.get("store_format") != STORE_FORMAT or "block_checksum" not in g:
        raise StoreError(f"{path}: written without block checksums (store_format "
                         f"{attrs.get('store_format')}, this lamsa writes {STORE_FORMAT}); "
                         "recompute it with --overwrite")
    axes = {}
    for name in ("beta", "tau", "damping"):
        try:
            axes[name] = np.asarray(g[name][:], dtype=float)
        except Exception as exc:
            axes[name] = None
            axes[f"{name}_error"] = _short(exc)
    axes["attrs"] = attrs
    return axes


def verify(path) -> StoreReport:
    """Check every block of a stored sweep (``.zarr`` store or ``.nc`` file).

    Beyond the paper (docs/sweeps.md).  Raises :class:`StoreError` when ``path`` holds
    no store at all; everything else (damaged metadata, coordinates, blocks) is
    reported in the returned :class:`StoreReport`.
    """
    p = Path(path)
    report = StoreReport(str(p))
    if str(p).endswith(".nc"):
        return _verify_netcdf(p, report)
    if not p.exists():
        left = _leftover(p)
        if left is None:
            raise StoreError(f"{p}: no such store")
        report.problems.append(f"the store was never completely created (an interrupted "
                               f"creation left {left.name}); rerun the sweep with --resume")
        return report
    try:
        g = open_group(p)
        if "map_format" in g.attrs:  # a non-linear map (lamsa.nonlinear_map): rows, not blocks
            from lamsa.nonlinear_map import verify_rows

            return verify_rows(g, report)
        axes = read_axes(g, p)
    except StoreError as exc:
        if "no such store" in str(exc) or "not a lamsa store" in str(exc):
            raise
        report.problems.append(str(exc).split(": ", 1)[1])
        return report
    attrs = axes["attrs"]
    for name in ("beta", "tau", "damping"):
        if axes[name] is None:
            report.problems.append(f"coordinate {name} unreadable ({axes[name + '_error']})")
    if report.problems:
        return report
    beta, tau, damping = axes["beta"], axes["tau"], axes["damping"]
    tb = int(attrs.get("tau_block", 0))
    if tb < 1 or attrs.get("axes_checksum") != axes_checksum(beta, tau, damping, tb):
        report.problems.append("coordinates damaged (they do not match the stored "
                               "axes_checksum)")
        return report
    _check_blocks(_Reader(group=g), report, beta, tau, damping, tb)
    return report


def _check_blocks(reader, report, beta, tau, damping, tb, load_into=None):
    for h, a, b in blocks(damping.size, tau.size, tb):
        k = a // tb
        status, reason = block_state(reader, h, k, a, b, float(damping[h]), beta, tau,
                                     load_into=load_into)
        report.blocks.append(BlockStatus(h, a, b, float(damping[h]), float(tau[a]),
                                         float(tau[b - 1]), status, reason))


def _verify_netcdf(p: Path, report: StoreReport) -> StoreReport:
    import xarray as xr

    if not p.is_file():
        raise StoreError(f"{p}: no such file")
    try:
        ds = xr.load_dataset(p)
    except Exception as exc:
        report.problems.append(f"unreadable ({_short(exc)})")
        return report
    if ds.attrs.get("store_format") != STORE_FORMAT or "block_checksum" not in ds:
        report.problems.append("written without block checksums; recompute it")
        return report
    beta, tau, damping = (ds[n].values.astype(float) for n in ("beta", "tau", "damping"))
    tb = int(ds.attrs.get("tau_block", 0))
    if tb < 1 or ds.attrs.get("axes_checksum") != axes_checksum(beta, tau, damping, tb):
        report.problems.append("coordinates damaged (they do not match the stored "
                               "axes_checksum)")
        return report
    _check_blocks(_Reader(dataset=ds), report, beta, tau, damping, tb)
    return report
