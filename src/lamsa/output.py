"""The one writer for every file and store lamsa produces (beyond the paper: data safety).

Every output goes through this module, so that the same rules hold everywhere:

* a file is written to a temporary file in the same directory, flushed with
  ``fsync`` and moved into place with ``os.replace`` (:func:`atomic_write`): a
  reader, or a run killed at any moment, sees either the old file or the complete
  new one, never a truncated file;
* an existing output is refused unless ``overwrite=True`` (:func:`check_output_path`);
* a directory output (a zarr store) carries an ownership marker
  (:data:`STORE_MARKER`, a sub-directory); lamsa replaces or deletes only directories that carry it,
  and replaces one only with a complete new directory (:func:`replace_dir`).

The errors are :class:`OutputError` (a ``ValueError``) with a one-line message that
names the path, so the CLI prints them as user errors (exit status 2).
See docs/sweeps.md ("Output safety").
"""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Callable

__all__ = ["OutputError", "check_output_path", "atomic_write", "STORE_MARKER", "is_lamsa_dir",
           "check_output_dir", "new_output_dir", "replace_dir", "remove_lamsa_dir", "mark_dir",
           "write_netcdf"]

#: name of the ownership marker file inside every directory lamsa writes (zarr stores)
STORE_MARKER = ".lamsa-store"


class OutputError(ValueError):
    """An output path lamsa refuses to write (one line, names the path)."""


def _parent_ok(p: Path) -> None:
    parent = p.absolute().parent
    if not parent.is_dir():
        raise OutputError(f"{p}: the directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{p}: the directory {parent} is not writable")


def check_output_path(path, *, overwrite: bool) -> Path:
    """Check that a *file* may be written at ``path``; returns it as a Path.

    Refuses (:class:`OutputError`): a missing or unwritable directory, a directory
    (or anything not a regular file) where a file is expected, an existing file
    unless ``overwrite``.
    """
    p = Path(path)
    if str(path) == "" or p.name in ("", ".", ".."):
        raise OutputError(f"{str(path)!r}: not a file name")
    _parent_ok(p)
    if p.is_dir():
        raise OutputError(f"{p}: is a directory, expected a file name")
    if p.exists() or p.is_symlink():
        if not p.is_file():
            raise OutputError(f"{p}: exists and is not a regular file")
        if not overwrite:
            raise OutputError(f"{p}: exists; pass --overwrite to replace it")
    return p


def _fsync_dir(d: Path) -> None:
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path, write: Callable[[Path], None], *, overwrite: bool) -> Path:
    """Write a file atomically: ``write(tmp)`` fills a temporary file beside ``path``,
    which is then fsync'ed and moved onto ``path`` (``os.replace``).

    The temporary name ends with the same suffix as ``path`` (writers such as
    matplotlib pick the format from it).  If ``write`` raises, the temporary file is
    removed and ``path`` is untouched.  Without ``overwrite`` an existing ``path`` is
    refused, also one that appears while writing (the final step is then a hard link,
    which never replaces).  Returns ``path`` as a Path.
    """
    p = check_output_path(path, overwrite=overwrite)
    parent = p.absolute().parent
    fd, tmp_name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=f".tmp{p.suffix}", dir=parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # as an ordinary new file, not mkstemp's 0600
        write(tmp)  # the writer truncates/replaces the empty temporary file
        if not tmp.is_file():
            raise OutputError(f"{p}: the writer produced no file")
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        if overwrite:
            os.replace(tmp, p)
        else:
            try:
                os.link(tmp, p)  # fails if p appeared meanwhile: never replaces
            except FileExistsError:
                raise OutputError(f"{p}: exists; pass --overwrite to replace it") from None
            except OSError:  # pragma: no cover - file systems without hard links
                if p.exists():
                    raise OutputError(f"{p}: exists; pass --overwrite to replace it") from None
                os.replace(tmp, p)
            else:
                tmp.unlink()
        _fsync_dir(parent)
    finally:
        if tmp.exists():
            tmp.unlink()
    return p


# ---------------------------------------------------------------- netCDF without xarray

def write_netcdf(path, variables, attrs: dict) -> None:
    """Write a netCDF-4 file of plain numpy arrays, encoded as ``xarray.Dataset.to_netcdf``
    encodes them (beyond the paper; issue 20: xarray, and the dask, pint and
    dask.distributed it imports while writing, cost ~3 s of CPU, more than a phase slice).

    ``variables`` is a list of (name, dims, array, attrs) in file order (data variables,
    then coordinates, as in a Dataset).  The encoding is xarray's CF default for the
    dtypes a sweep holds: bool -> int8 with the attribute ``dtype = "bool"``; floats with
    ``_FillValue = NaN``; integers without a fill value; contiguous, uncompressed.
    ``tests/test_output_netcdf.py`` checks that the file equals the one xarray writes.
    Call it through :func:`atomic_write`.  Attribute values: str, int, float.
    """
    import netCDF4
    import numpy as np

    def check_attrs(where, a):
        for k, v in a.items():
            if isinstance(v, bool) or not isinstance(v, (str, int, float, np.integer,
                                                           np.floating)):
                raise TypeError(f"write_netcdf: attribute {k!r} of {where}: "
                                f"{type(v).__name__} is not supported")

    check_attrs("the file", attrs)
    sizes: dict = {}
    for name, dims, arr, vattrs in variables:
        check_attrs(name, vattrs)
        if arr.dtype.kind not in "biuf":
            raise TypeError(f"write_netcdf: {name}: dtype {arr.dtype} is not supported")
        for d, n in zip(dims, arr.shape, strict=True):
            if sizes.setdefault(d, n) != n:
                raise ValueError(f"write_netcdf: dimension {d!r} has sizes {sizes[d]} and {n}")
    nc = netCDF4.Dataset(str(path), mode="w", clobber=True, format="NETCDF4")
    try:
        for d, n in sizes.items():
            nc.createDimension(d, n)
        for k, v in attrs.items():
            nc.setncattr(k, v)
        for name, dims, arr, vattrs in variables:
            vattrs = dict(vattrs)
            fill = None
            if arr.dtype.kind == "b":
                arr = arr.astype(np.int8)
                vattrs["dtype"] = "bool"
            elif arr.dtype.kind == "f":
                fill = np.nan
            # the arguments xarray's netCDF4 backend passes (xarray.backends.netCDF4_)
            var = nc.createVariable(name, arr.dtype, tuple(dims), zlib=False, complevel=4,
                                    shuffle=True, fletcher32=False, contiguous=False,
                                    chunksizes=None, endian="native", fill_value=fill)
            var.setncatts(vattrs)
            var.set_auto_maskandscale(False)
            var[...] = arr
    finally:
        nc.close()


# ---------------------------------------------------------------- directories (zarr stores)

def mark_dir(path, **info) -> None:
    """Write the ownership marker into the directory ``path`` (fsync'ed).

    The marker is a sub-directory :data:`STORE_MARKER` holding a ``zarr.json`` that
    describes an empty zarr group (attributes ``writer: lamsa``), so that zarr and
    xarray read a marked store without complaint."""
    from lamsa import __version__

    m = Path(path) / STORE_MARKER
    m.mkdir(exist_ok=True)
    body = json.dumps({"zarr_format": 3, "node_type": "group",
                       "attributes": {"writer": "lamsa", "lamsa_version": __version__, **info}})
    tmp = m / "zarr.json.tmp"
    with open(tmp, "w") as f:
        f.write(body + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, m / "zarr.json")
    _fsync_dir(m)
    _fsync_dir(Path(path))


def is_lamsa_dir(path) -> bool:
    """True if ``path`` is a directory (not a link) carrying lamsa's ownership marker."""
    p = Path(path)
    m = p / STORE_MARKER / "zarr.json"
    if not (p.is_dir() and not p.is_symlink() and m.is_file()):
        return False
    try:
        return json.loads(m.read_text())["attributes"]["writer"] == "lamsa"
    except (OSError, ValueError, KeyError, TypeError):
        return False


def check_output_dir(path, *, overwrite: bool) -> Path:
    """Check that a *directory* output (a zarr store) may be created or replaced at ``path``.

    Refuses a missing or unwritable parent directory, a file where a directory is
    expected, an existing directory unless ``overwrite``, and, even with
    ``overwrite``, a directory lamsa did not write (no :data:`STORE_MARKER`).
    """
    p = Path(path)
    if str(path) == "" or p.name in ("", ".", ".."):
        raise OutputError(f"{str(path)!r}: not a directory name")
    _parent_ok(p)
    if p.is_symlink():
        raise OutputError(f"{p}: is a symbolic link; lamsa does not replace it")
    if p.exists():
        if not p.is_dir():
            raise OutputError(f"{p}: exists and is not a directory")
        if not overwrite:
            raise OutputError(f"{p}: exists; pass --overwrite or --resume")
        if not is_lamsa_dir(p):
            raise OutputError(f"{p}: not written by lamsa (no {STORE_MARKER} marker); "
                              "refusing to replace it, remove it yourself")
    return p


def new_output_dir(path, tag: str = "new") -> Path:
    """A fresh, marked, empty directory beside ``path`` (same file system), named
    ``.NAME.lamsa-TAG``; a leftover of an earlier interrupted run with that name is
    removed first, but only if lamsa wrote it."""
    p = Path(path)
    _parent_ok(p)
    tmp = p.absolute().parent / f".{p.name}.lamsa-{tag}"
    if tmp.exists() or tmp.is_symlink():
        remove_lamsa_dir(tmp)
    tmp.mkdir()
    mark_dir(tmp)
    return tmp


def remove_lamsa_dir(path) -> None:
    """Delete the directory ``path``, only if lamsa wrote it (else :class:`OutputError`)."""
    p = Path(path)
    if not is_lamsa_dir(p):
        raise OutputError(f"{p}: not written by lamsa (no {STORE_MARKER} marker); "
                          "refusing to delete it")
    shutil.rmtree(p)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); False if unsupported.

    Hand-written because the standard library has no atomic exchange of two names."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    rc = fn(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE)
    return rc == 0


def replace_dir(new, path, *, overwrite: bool) -> Path:
    """Move the complete directory ``new`` onto ``path``; the old ``path`` (which must
    carry lamsa's marker) is deleted only after the new one is in place.

    On Linux the two names are exchanged atomically; elsewhere the old directory is
    first renamed aside (``.NAME.lamsa-old``), so that an interruption leaves either
    ``path`` or that renamed copy, never a half-deleted store.
    """
    new, p = Path(new), Path(path)
    if not is_lamsa_dir(new):
        raise OutputError(f"{new}: not a lamsa directory")
    if not (p.exists() or p.is_symlink()):
        os.rename(new, p)
        _fsync_dir(p.absolute().parent)
        return p
    check_output_dir(p, overwrite=overwrite)
    if _exchange(new, p):
        _fsync_dir(p.absolute().parent)
        shutil.rmtree(new)  # now the old store, marked
        return p
    old = p.absolute().parent / f".{p.name}.lamsa-old"  # pragma: no cover - non-Linux
    if old.exists():  # pragma: no cover
        remove_lamsa_dir(old)
    os.rename(p, old)  # pragma: no cover
    os.rename(new, p)  # pragma: no cover
    _fsync_dir(p.absolute().parent)  # pragma: no cover
    shutil.rmtree(old)  # pragma: no cover
    return p  # pragma: no cover
