"""Registry of the paper's figures: one function per figure, run by ``lamsa reproduce``.

A figure module ``lamsa.figures.<topic>`` decorates its functions with
:func:`register`; each function has the signature ``func(outdir: Path, quick: bool)
-> list[Path]`` and writes its file(s) into ``outdir``.  ``quick=True`` is the
coarse setting used by ``make demo`` and the tests.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

__all__ = ["Figure", "Job", "register", "registry", "show_files", "FIGURE_MODULES",
           "run_cache", "shared", "cache_key"]

# Modules that register figures; missing ones are skipped so issues land independently.
FIGURE_MODULES = (
    "release",
    "phase",
    "efficiency",
    "elastica",
    "protocols",
    "airborne",
    "nonlinear",
    "latch",
)


@dataclass(frozen=True)
class Figure:
    """A reproducible figure: ``name`` (file stem), the paper figure it shows, its maker."""

    name: str
    paper_ref: str
    make: Callable[[Path, bool], list[Path]]
    description: str = ""
    #: ``jobs(quick) -> list[Job]``: the independent computations the figure asks for
    #: through :func:`shared`, so that ``lamsa reproduce`` can run them in worker
    #: processes before the figure is drawn (None: the figure is one piece of work)
    jobs: Callable[[bool], list] | None = None
    #: rough CPU seconds of the full (not quick) figure without its jobs, for scheduling
    cost: float = 1.0


@dataclass(frozen=True)
class Job:
    """One call ``func(*args, **kwargs)`` that a figure asks for through :func:`shared`.

    ``func`` must be a module-level function (it is pickled to a worker process) and pure;
    ``cost`` is a rough CPU time in seconds (the runner starts the longest first).
    """

    func: Callable
    args: tuple = ()
    kwargs: dict | None = None
    cost: float = 1.0

    def key(self):
        return cache_key(self.func, self.args, self.kwargs or {})

    def run(self):
        return self.func(*self.args, **(self.kwargs or {}))


_REGISTRY: dict[str, Figure] = {}


def register(name: str, paper_ref: str, description: str = "", *, jobs=None,
             cost: float = 1.0):
    """Decorator adding a figure function to the registry under ``name`` (``jobs`` and
    ``cost``: see :class:`Figure`)."""

    def deco(func):
        if name in _REGISTRY and _REGISTRY[name].make is not func:
            raise RuntimeError(f"figure {name!r} registered twice")
        _REGISTRY[name] = Figure(name, paper_ref, func, description or (func.__doc__ or "").strip(),
                                 jobs, float(cost))
        return func

    return deco


def registry() -> dict[str, Figure]:
    """All registered figures, importing every available figure module first."""
    for mod in FIGURE_MODULES:
        modname = f"lamsa.figures.{mod}"
        if importlib.util.find_spec(modname) is not None:
            importlib.import_module(modname)
    return dict(_REGISTRY)


def show_files(paths) -> list:
    """Show the PNG files a figure wrote, one matplotlib figure each, at their own size.

    Beyond the paper: a display helper for the gallery (docs/gallery) and notebooks, so
    that a script shows exactly the file ``lamsa reproduce`` writes.  Files that are not
    PNG images (netCDF data, GIF animations) are listed on stdout instead.

    Parameters
    ----------
    paths : iterable of str or Path
        The files, e.g. the list returned by ``registry()[name].make(outdir, quick)``.

    Returns
    -------
    list of (matplotlib.figure.Figure, matplotlib.axes.Axes)
        One pair per PNG file shown.
    """
    import matplotlib.pyplot as plt

    shown = []
    for path in map(Path, paths):
        if path.suffix.lower() != ".png":
            print("also written:", path.name)
            continue
        image = plt.imread(path)
        fig, ax = plt.subplots(figsize=(image.shape[1] / 100, image.shape[0] / 100), dpi=100)
        ax.imshow(image)
        ax.set_axis_off()
        shown.append((fig, ax))
    return shown


# ------------------------------------------------------------ results shared between figures

_RUN_CACHE: dict | None = None


@contextlib.contextmanager
def run_cache(prefill: dict | None = None):
    """Within this block :func:`shared` computes each distinct call once (``lamsa
    reproduce`` wraps its whole run in it); the results are dropped at the end.
    ``prefill``: {:func:`cache_key`: result} already computed (by a worker process)."""
    global _RUN_CACHE
    outer = _RUN_CACHE
    _RUN_CACHE = {} if outer is None else outer
    if prefill:
        _RUN_CACHE.update(prefill)
    try:
        yield _RUN_CACHE
    finally:
        _RUN_CACHE = outer


def _key(x):
    """A hashable key of an argument: numbers, strings, None, tuples/lists/dicts of them and
    numpy arrays (by dtype, shape and a BLAKE2b digest of the bytes)."""
    import numpy as np

    if isinstance(x, np.ndarray):
        return ("ndarray", x.dtype.str, x.shape,
                hashlib.blake2b(np.ascontiguousarray(x).tobytes(), digest_size=16).hexdigest())
    if isinstance(x, (list, tuple)):
        return (type(x).__name__, tuple(_key(v) for v in x))
    if isinstance(x, dict):
        return ("dict", tuple(sorted((k, _key(v)) for k, v in x.items())))
    if isinstance(x, np.generic):
        return ("np", x.dtype.str, x.item())
    if x is None or isinstance(x, (bool, int, float, str)):
        return (type(x).__name__, x)
    raise TypeError(f"shared(): cannot key an argument of type {type(x).__name__}")


def shared(func, *args, **kwargs):
    """``func(*args, **kwargs)``, computed once per distinct call inside :func:`run_cache`
    (outside it, simply called).  For pure computations that several figures use; the
    result is shared, so the callers must not modify it."""
    if _RUN_CACHE is None:
        return func(*args, **kwargs)
    key = cache_key(func, args, kwargs)
    if key not in _RUN_CACHE:
        _RUN_CACHE[key] = func(*args, **kwargs)
    return _RUN_CACHE[key]


def cache_key(func, args: tuple, kwargs: dict):
    """The key of the call ``func(*args, **kwargs)`` in the run cache (:func:`shared`)."""
    return (func.__module__, func.__qualname__, _key(tuple(args)), _key(dict(kwargs)))
