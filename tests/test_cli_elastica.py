"""CLI: lamsa elastica, lamsa case, and the elastica figures."""

import json

import pytest

from lamsa.cli import main

KEYS = {"curvature_length", "beta", "latch_force", "latch_force_linear", "stored_energy",
        "stored_energy_linear", "exists"}


def test_elastica_json(capsys):
    assert main(["elastica", "--curvature", "2", "--beta", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert KEYS <= set(out)
    assert out["exists"] is True
    assert out["latch_force_linear"] == pytest.approx(6 - 5 / 8, rel=1e-14)
    assert out["latch_force"] == pytest.approx(out["latch_force_linear"], rel=0.02)


def test_elastica_beyond_fold(capsys):
    assert main(["elastica", "--curvature", "14", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["exists"] is False and "fold" in out["message"]


def test_elastica_elliptic_text(capsys):
    assert main(["elastica", "--curvature", "3", "--method", "elliptic"]) == 0
    assert "latch force" in capsys.readouterr().out


def test_elastica_bad_input(capsys):
    assert main(["elastica", "--curvature", "-1"]) == 2
    assert "curvature" in capsys.readouterr().err
    assert main(["elastica", "--curvature", "nan"]) == 2
    err = capsys.readouterr().err
    assert "finite" in err and "Traceback" not in err
    assert main(["elastica", "--curvature", "1", "--beta", "2", "--method", "elliptic"]) == 2


@pytest.mark.parametrize("name", ["larva", "strip"])
def test_case_json(capsys, name):
    assert main(["case", name, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["name"] == name and out["provenance"]


def test_case_text(capsys):
    assert main(["case", "larva", "--section", "rod", "--density", "rod"]) == 0
    assert "reproduced" in capsys.readouterr().out
    assert main(["case", "strip", "--section", "rod"]) == 2


@pytest.mark.slow
def test_figures_quick(tmp_path):
    from lamsa.figures import registry

    figs = registry()
    for name in ("fig3_latch_force", "si_stored_energy", "elastica_shapes"):
        paths = figs[name].make(tmp_path, True)
        assert all(p.exists() and p.stat().st_size > 1000 for p in paths)
