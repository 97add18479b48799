"""lamsa: latch-mediated, spring-actuated jumping of elastic bodies.

Implements and extends M. Sune, L. Selva, C. Arratia, J. Wettlaufer and D. Vella,
"Shape matters: Body dynamics underlies efficient jumping" (main text and SI).
The dimensionless mathematics lives in :mod:`lamsa.core`; units, case studies,
sweeps, plotting and the command line are layers on top of it.
"""

# Top-level conveniences, imported on first use so that ``import lamsa`` stays light
# (no numba, xarray, matplotlib or pint until a name is asked for).  name -> (module, attribute)
_LAZY = {
    "jump": ("lamsa.core.shell.jump", "jump"),
    "phase_diagram": ("lamsa.sweep", "phase_diagram"),
    "Device": ("lamsa.device", "Device"),
    "design": ("lamsa.designer", "design"),
}


def _lazy_available(name: str) -> bool:
    from importlib.util import find_spec

    return find_spec(_LAZY[name][0]) is not None


def __getattr__(name: str):
    if name in _LAZY and _lazy_available(name):
        from importlib import import_module

        value = getattr(import_module(_LAZY[name][0]), _LAZY[name][1])
        globals()[name] = value  # later look-ups skip __getattr__
        return value
    if name == "__version__":  # importlib.metadata costs ~0.1 s at start-up: on first use
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("lamsa")
        except PackageNotFoundError:  # pragma: no cover - running from a source tree
            value = "0.0.0+unknown"
        globals()["__version__"] = value
        return value
    raise AttributeError(f"module 'lamsa' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | {"__version__"} | {n for n in _LAZY if _lazy_available(n)})


__all__ = ["__version__", *(n for n in _LAZY if _lazy_available(n))]
