"""The documentation site and the packaging around it (docs/README.md, issue 15).

The site itself is built by ``make docs`` (part of ``make test``, before pytest): that build
executes every tutorial and gallery script and fails on any warning.  These tests check what
the build relies on: every public name of lamsa is in the API reference, every figure of the
registry has a gallery script, the tutorials are notebooks; and the packaging promises: the
version in one place, a light ``import lamsa``, optional dependencies that name their extra.
"""

import importlib
import importlib.metadata
import os
import pkgutil
import re
import subprocess
import sys
import tomllib
import zlib
from pathlib import Path

import pytest

import lamsa

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
INVENTORY = DOCS / "_build" / "html" / "objects.inv"


def public_names() -> list[str]:
    """``module.name`` for every name in ``__all__`` of every public lamsa module."""
    names = []
    mods = ["lamsa"] + [m.name for m in pkgutil.walk_packages(lamsa.__path__, prefix="lamsa.")]
    for modname in mods:
        if any(part.startswith("_") for part in modname.split(".")):
            continue
        mod = importlib.import_module(modname)
        names += [f"{modname}.{n}" for n in getattr(mod, "__all__", ())
                  if not (n.startswith("__") and n.endswith("__"))]
    return names


def inventory_names(path: Path) -> set[str]:
    """Object names of a Sphinx ``objects.inv`` (version 2: 4 header lines, then zlib)."""
    raw = path.read_bytes()
    header_end = 0
    for _ in range(4):
        header_end = raw.index(b"\n", header_end) + 1
    text = zlib.decompress(raw[header_end:]).decode()
    return {line.split(" ", 1)[0] for line in text.splitlines() if line.strip()}


def test_public_names_are_listed():
    names = public_names()
    # the layers the README promises, and the top-level conveniences
    for expected in ("lamsa.core.shell.jump.jump", "lamsa.sweep.phase_diagram", "lamsa.jump",
                     "lamsa.phase_diagram", "lamsa.units.Groups", "lamsa.fitting.fit_damping"):
        assert expected in names
    assert len(names) == len(set(names))


def test_every_public_name_is_in_the_api_reference():
    if not INVENTORY.exists():
        if os.environ.get("LAMSA_REQUIRE_DOCS"):
            pytest.fail(f"{INVENTORY} missing: `make docs` did not run")
        pytest.skip("the site is not built here (make docs); make test builds it first")
    documented = inventory_names(INVENTORY)
    missing = [n for n in public_names() if n not in documented]
    assert not missing, (f"not in the API reference (if the site was built before these "
                         f"names existed, run `make docs` again): {missing}")


def test_every_figure_has_a_gallery_script():
    from lamsa.figures import registry

    scripts = {p.name: p.read_text() for p in (DOCS / "gallery").glob("plot_*.py")}
    for name in registry():
        hits = [s for s, text in scripts.items() if f'registry()["{name}"]' in text]
        assert len(hits) == 1, f"figure {name}: gallery scripts {hits}"
    assert len(scripts) == len(registry()), "a gallery script for a figure no longer registered"


def test_tutorials_are_executable_myst_notebooks():
    tutorials = sorted((DOCS / "tutorials").glob("*.md"))
    numbers = {int(p.name[:2]) for p in tutorials}
    assert {1, 2, 3, 5, 6} <= numbers
    if importlib.util.find_spec("lamsa.device") is not None:
        assert 4 in numbers, "the device layer exists: tutorial 4 (your own strip) is due"
    for path in tutorials:
        text = path.read_text()
        assert text.startswith("---\n") and "kernelspec:" in text.split("---")[1], path.name
        assert text.count("```{code-cell}") >= 2, path.name


def test_version_is_the_package_metadata():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert lamsa.__version__ == importlib.metadata.version("lamsa")
    cff = (ROOT / "CITATION.cff").read_text()
    assert re.search(r"^version: (\S+)$", cff, re.M).group(1) == meta["version"]
    out = subprocess.run([sys.executable, "-c", "from lamsa.cli import main; main(['--version'])"],
                         capture_output=True, text=True, check=True).stdout
    assert out.strip() == f"lamsa {lamsa.__version__}"
    assert meta["license"] == "BSD-3-Clause" and "BSD 3-Clause" in (ROOT / "LICENSE").read_text()


def test_import_lamsa_is_light_and_conveniences_are_lazy():
    code = ("import sys, lamsa\n"
            "heavy = [m for m in ('numba', 'xarray', 'matplotlib', 'scipy', 'pint') "
            "if m in sys.modules]\n"
            "assert not heavy, heavy\n"
            "from lamsa.core.shell.jump import jump\n"
            "from lamsa.sweep import phase_diagram\n"
            "assert lamsa.jump is jump and lamsa.phase_diagram is phase_diagram\n"
            "assert {'jump', 'phase_diagram'} <= set(dir(lamsa)) & set(lamsa.__all__)\n"
            "import importlib.util\n"
            "if importlib.util.find_spec('lamsa.device'):\n"
            "    from lamsa.device import Device\n"
            "    assert lamsa.Device is Device and 'Device' in lamsa.__all__\n")
    subprocess.run([sys.executable, "-c", code], check=True, env={**os.environ})
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        lamsa.no_such_name  # noqa: B018


def test_optional_dependency_names_its_extra():
    from lamsa._optional import OptionalDependencyError, require

    assert require("math").sqrt(4.0) == 2.0
    with pytest.raises(OptionalDependencyError, match=r"pip install 'lamsa\[zarr\]'"):
        require("lamsa_no_such_module", extra="zarr", feature="-o OUT.zarr")


def test_cli_missing_optional_dependency_is_one_line(monkeypatch, capsys, tmp_path):
    import lamsa._optional as optional
    from lamsa.cli import main

    real = optional.importlib.import_module

    def fake(name, *args):
        if name in ("zarr", "distributed"):
            raise ImportError(f"No module named {name!r}")
        return real(name, *args)

    monkeypatch.setattr(optional.importlib, "import_module", fake)
    for flags, extra in ((["-o", str(tmp_path / "x.zarr")], "zarr"),
                         (["-o", str(tmp_path / "x.nc"), "--scheduler", "local"], "dask")):
        status = main(["phase", "--beta", "1", "--tau", "0.1", "--damping", "0", *flags])
        err = capsys.readouterr().err
        assert status == 2
        assert len(err.strip().splitlines()) == 1 and f"'lamsa[{extra}]'" in err, err


def test_core_install_is_light_and_dev_pulls_everything():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    core = {re.split(r"[<>=\[ ]", d)[0].lower() for d in meta["dependencies"]}
    assert not core & {"dask", "distributed", "zarr", "netcdf4", "sphinx", "pytest"}
    extras = meta["optional-dependencies"]
    for name in ("dask", "zarr", "netcdf", "docs", "all", "dev"):
        assert name in extras
    all_extras = extras["all"][0]
    for name in ("dask", "zarr", "netcdf", "docs"):
        assert name in all_extras
    assert any(d.startswith("lamsa[all]") for d in extras["dev"])


def test_show_files_shows_each_png_at_its_size_and_lists_the_rest(tmp_path, capsys):
    # the gallery scripts' shared display step (lamsa.figures.show_files)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lamsa.figures import show_files

    fig = plt.figure(figsize=(3, 2), dpi=100)
    fig.savefig(tmp_path / "a.png", dpi=100)
    plt.close(fig)
    (tmp_path / "b.nc").write_bytes(b"")
    shown = show_files([tmp_path / "a.png", str(tmp_path / "b.nc")])
    assert len(shown) == 1
    assert tuple(shown[0][0].get_size_inches() * 100) == pytest.approx((300, 200))
    assert "also written: b.nc" in capsys.readouterr().out
    plt.close("all")
