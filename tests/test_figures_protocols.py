"""Figures of lamsa.figures.protocols in quick mode (SI Fig. 1Dforces, 1Dmassspring; beyond)."""

from lamsa.figures import registry


def test_protocol_figures_quick(tmp_path):
    figs = registry()
    for name in ("si_release_protocols", "si_massspring", "shell_protocol_efficiency"):
        paths = figs[name].make(tmp_path, True)
        assert paths and all(p.exists() and p.stat().st_size > 10_000 for p in paths)
