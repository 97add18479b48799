"""Every registered figure, rendered in quick mode, passes the mechanical checks of
:mod:`lamsa.figures.checks` (issue 16: "Figures a reviewer accepts").

The checks themselves are tested first on figures built to fail them.  Rendering the
cheap figures runs by default; the expensive ones (seconds to a minute each in quick mode)
are marked ``slow``.
"""

from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from lamsa.figures import registry  # noqa: E402
from lamsa.figures.checks import check_figure  # noqa: E402
from lamsa.plotting.colors import h_color, h_colors  # noqa: E402

# quick-mode figures that render in a few seconds on a quiet machine (the default run)
CHEAP = {
    "release_beta10_tau0.01_H0.1", "fig2b_phase_boundaries", "si_phase_H0", "si_phase_H001",
    "si_release_protocols", "si_airborne_fit", "nonlinear_filmstrip", "latch_force_fit",
    "elastica_shapes", "linear_validity",
}


# -- the checks catch what they should ----------------------------------------------------

def _fig(**kw):
    fig, ax = plt.subplots(figsize=(5, 4), constrained_layout=True, **kw)
    return fig, ax


def test_good_figure_passes():
    fig, ax = _fig()
    x = np.geomspace(1e-3, 1, 20)
    ax.plot(x, x**2, color=h_color(0.1), label=r"$H = 0.1$")
    ax.set_xscale("log")
    ax.set_xlabel(r"$\tau$")
    ax.legend()
    assert check_figure(fig) == []
    plt.close(fig)


def test_overlapping_text_is_flagged():
    fig, ax = _fig()
    ax.plot([0, 1], [0, 1], label="a")
    ax.legend()
    ax.text(0.5, 0.5, "first label")
    ax.text(0.5, 0.5, "second label")
    assert any("overlaps" in p for p in check_figure(fig))
    plt.close(fig)


def test_text_off_canvas_is_flagged():
    fig, ax = _fig()
    fig.text(0.95, 0.5, "a long note that runs off the right edge")
    assert any("leaves the canvas" in p for p in check_figure(fig))
    plt.close(fig)


def test_small_axes_are_flagged():
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    ax.plot([-0.5, 0.5], [0, 0.05])
    ax.set_aspect("equal")  # the elastica_shapes strip before issue 16
    assert any("of the canvas" in p for p in check_figure(fig))
    plt.close(fig)


def test_log_spaced_data_on_linear_axes_is_flagged():
    fig, ax = _fig()
    b = np.geomspace(0.1, 30, 12)
    ax.scatter(*np.meshgrid(b, b), s=3)
    assert any("log-spaced" in p for p in check_figure(fig))
    plt.close(fig)


def test_line_missing_from_legend_is_flagged():
    fig, ax = _fig()
    ax.plot([0, 1], [0, 1], "r-", label="one")
    ax.plot([0, 1], [1, 0], "b:")
    ax.legend()
    assert any("is in no legend" in p for p in check_figure(fig))
    plt.close(fig)


def test_wrong_h_colour_and_plain_symbols_are_flagged():
    fig, ax = _fig()
    ax.plot([0, 1], [0, 1], color="tab:pink", label=r"$H = 1$")
    ax.legend()
    ax.set_title("beta = 1 (issue 8)")
    problems = check_figure(fig)
    assert any("h_color" in p for p in problems)
    assert any("plain-text symbol 'beta'" in p for p in problems)
    assert any("history" in p for p in problems)
    plt.close(fig)


def test_unicode_greek_plain_h_and_latex_labels_are_flagged():
    fig, ax = _fig()
    ax.plot([0, 1], [0, 1], label="exponential, \u03b2=1")  # the protocol legend before
    ax.legend()
    ax.set_title("Latch-release protocols (SI eq:relaxation), H = 2")
    problems = check_figure(fig)
    assert any("symbol '\u03b2' outside mathtext" in p for p in problems)
    assert any("symbol 'H = 2' outside mathtext" in p for p in problems)
    assert any("LaTeX label" in p for p in problems)
    plt.close(fig)
    fig, ax = _fig()  # the same in mathtext passes
    ax.plot([0, 1], [0, 1], label=r"exponential, $\beta=1$")
    ax.legend()
    ax.set_title(r"Latch-release protocols, $H = 2$, $T_1 = 2\pi/\omega_1$")
    assert check_figure(fig) == []
    plt.close(fig)


# -- one colour per H -----------------------------------------------------------------------

def test_h_colour_is_a_function_of_h_alone():
    # the set of H a figure shows does not change a colour (Fig. 2A vs 2B vs Fig. 4)
    assert h_colors([0.1, 1.0])[1.0] == h_colors([0.0, 0.5, 1.0, 10.0])[1.0] == h_color(1.0)
    paper = (0.0, 0.01, 0.1, 0.5, 1.0, 2.0, 10.0)
    assert len({h_color(h) for h in paper}) == len(paper)


def test_h_colour_largest_h_is_visible_on_white():
    from matplotlib.colors import to_rgb

    # relative luminance (WCAG); white is 1.  The pale yellow of YlOrBr at H = 10 had
    # L ~ 0.9; 0.55 keeps a contrast ratio of about 1.7 on white at least, the lines
    # being 1.6 pt wide (a contrast threshold for thick lines, not text)
    def lum(c):
        r = [v / 12.92 if v <= 0.03928 else ((v + 0.055) / 1.055) ** 2.4 for v in to_rgb(c)]
        return 0.2126 * r[0] + 0.7152 * r[1] + 0.0722 * r[2]

    assert lum(h_color(10.0)) < 0.55
    with pytest.raises(ValueError, match="damping"):
        h_color(-1.0)


# -- phase --plot: log axes, every H -------------------------------------------------------

def _synthetic_sweep(beta, tau, Hs):
    import xarray as xr

    B, T = np.meshgrid(beta, tau, indexing="ij")
    jumped = np.stack([T < 24 * B / np.pi**3 / (1 + 3 * h) for h in Hs])
    ratio = np.where(jumped, 1 + T, np.nan)
    return xr.Dataset({"jumped": (("damping", "beta", "tau"), jumped),
                       "t_jump_over_T1": (("damping", "beta", "tau"), ratio)},
                      coords={"damping": list(Hs), "beta": beta, "tau": tau})


def test_phase_plot_log_grid_on_log_axes_every_h():
    from lamsa.plotting.phase import plot_phase_slices

    ds = _synthetic_sweep(np.geomspace(0.1, 30, 16), np.geomspace(1e-3, 3, 16), (0, 0.1, 1))
    fig, axes = plot_phase_slices(ds)
    shown = [ax for ax in axes.flat if ax.get_visible()]
    assert len(shown) == 3
    assert all(ax.get_xscale() == "log" and ax.get_yscale() == "log" for ax in shown)
    assert [ax.get_title() for ax in shown] == ["$H = 0$", "$H = 0.1$", "$H = 1$"]
    assert check_figure(fig) == []
    plt.close(fig)


# -- every registered figure ---------------------------------------------------------------

def _render(name, tmp_path, monkeypatch):
    """Make figure ``name`` (quick) and return the problems of every figure it saves."""
    found, figs = [], []
    orig = Figure.savefig

    def savefig(self, *a, **k):
        found.extend(check_figure(self))
        figs.append(self)
        return orig(self, *a, **k)

    monkeypatch.setattr(Figure, "savefig", savefig)
    paths = registry()[name].make(tmp_path, True)
    assert paths and all(p.exists() for p in paths)
    return found, figs


@pytest.mark.parametrize("name", [
    n if n in CHEAP else pytest.param(n, marks=pytest.mark.slow) for n in registry()])
def test_registered_figure_passes_checks(name, tmp_path, monkeypatch):
    problems, _ = _render(name, tmp_path, monkeypatch)
    assert problems == []


@pytest.mark.slow
def test_h_colours_agree_across_figures(tmp_path, monkeypatch):
    # Fig. 2A, 2B and 4 share H = 0.1 and H = 1 (quick mode): one colour each, h_color(H)
    seen: dict[float, set] = {}
    for name in ("fig2a_phase_regions", "fig2b_phase_boundaries", "fig4_efficiency"):
        _, figs = _render(name, tmp_path, monkeypatch)
        for fig in figs:
            for ax in fig.axes:
                leg = ax.get_legend()
                if leg is None:
                    continue
                for h, t in zip(leg.legend_handles, leg.get_texts()):
                    m = re.search(r"H\s*=\s*([0-9.]+)", t.get_text())
                    if m:
                        seen.setdefault(float(m.group(1)), set()).add(h.get_color())
    assert {0.1, 1.0} <= set(seen)
    for H, cols in seen.items():
        assert {matplotlib.colors.to_hex(c) for c in cols} == {h_color(H)}, H


# -- the contact sheet ----------------------------------------------------------------------

def test_reproduce_writes_contact_sheet(tmp_path, capsys):
    from lamsa.cli import main
    from lamsa.figures.contact_sheet import CAPTIONS, CHANGES, MARKER

    assert main(["reproduce", "--quick", "--quiet", "--only", "si_release_protocols",
                 "-o", str(tmp_path)]) == 0
    index = tmp_path / "index.html"
    assert str(index) in capsys.readouterr().out
    text = index.read_text(encoding="utf-8")
    assert text.startswith(MARKER)
    assert 'src="si_release_protocols.png"' in text
    assert "Force-controlled latch release" in text and "What lamsa changed" in text
    # a second run into the same folder (--overwrite) keeps the first figure on the sheet
    assert main(["reproduce", "--quick", "--quiet", "--only", "si_phase_H0",
                 "-o", str(tmp_path), "--overwrite"]) == 0
    text = index.read_text(encoding="utf-8")
    assert 'src="si_release_protocols.png"' in text and 'src="si_phase_H0.png"' in text
    # every paper figure of the registry has its caption and its changes written down
    paper = [n for n, f in registry().items() if not f.paper_ref.startswith("beyond")]
    assert [n for n in paper if n not in CHANGES] == []
    # one release (SI eq:R, eq:Z) and the elastica shapes are no figure of the paper
    assert sorted(n for n in paper if n not in CAPTIONS) == \
        ["elastica_shapes", "release_beta10_tau0.01_H0.1"]


def test_legend_over_the_curves_is_flagged():
    fig, ax = _fig()
    x = np.linspace(0, 1, 50)
    for k in range(6):
        ax.plot(x, 0.5 + 0.02 * k + 0 * x, label=f"curve {k} with a long label")
    ax.legend(loc="center")  # the plot-release legend before issue 16
    assert any("the legend hides" in p for p in check_figure(fig))
    plt.close(fig)


# -- quick mode shows the full figure's features (docs/figures.md) -------------------------

def _curve_fig(x, y, dips=(), labels=("a",)):
    fig, ax = _fig()
    ax.plot(x, y, color="C0", label=labels[0])
    if len(dips):
        ax.plot(dips, np.interp(dips, x, y), "o", color="C1", label="dips")
    ax.set_xlim(0, 1)
    ax.set_ylim(-1.1, 1.1)
    ax.legend()
    return fig


def _feat(fig):
    from lamsa.figures.checks import figure_features

    f = figure_features(fig)
    plt.close(fig)
    return f


def test_compare_features_passes_a_coarser_copy_and_flags_what_differs():
    from lamsa.figures.checks import compare_features

    xf, xq = np.linspace(0, 1, 400), np.linspace(0, 1, 40)
    full = _feat(_curve_fig(xf, np.sin(6 * xf), dips=[0.785]))
    # the same curve and dip, sampled 10x coarser: the same figure
    assert compare_features(_feat(_curve_fig(xq, np.sin(6 * xq), dips=[0.78])), full) == []
    # the curve 10 % of the axes off
    p = compare_features(_feat(_curve_fig(xq, np.sin(6 * xq) + 0.22, dips=[0.78])), full)
    assert len(p) == 1 and "curve" in p[0]
    # a dip missing, or one full mode does not have
    for dips in ([], [0.2, 0.78]):
        p = compare_features(_feat(_curve_fig(xq, np.sin(6 * xq), dips=dips)), full)
        assert any("markers" in s or "families" in s for s in p), dips
    # another legend entry
    p = compare_features(_feat(_curve_fig(xq, np.sin(6 * xq), dips=[0.78], labels=("b",))),
                         full)
    assert any("legend differ" in s for s in p)


def _sizes_only(outdir, quick):
    n = 16 if quick else 64
    beta = np.geomspace(0.1, 1, 5 if quick else 20)
    return _helper(beta, n, quick)


def _helper(beta, n, quick):
    return beta, n, (1e-2 if quick else 1e-4)


def _shared_sizes(outdir, quick):
    from lamsa.figures import shared

    return shared(_helper, np.ones(3), (6, 101) if quick else (48, None), bool(quick))


def _other_curves(outdir, quick):
    Hs = (0.1, 1.0) if quick else (0.0, 0.1, 1.0)
    if quick:
        return Hs
    return _helper(Hs, 3, quick)


def test_quick_branches_accept_sizes_and_report_plan_changes():
    from lamsa.figures.checks import quick_branches

    assert quick_branches(_sizes_only) == []  # numbers only, followed into _helper
    assert quick_branches(_shared_sizes) == []  # through shared() and bool(); None a size
    found = quick_branches(_other_curves)
    assert len(found) == 2
    assert any("Hs = (0.1, 1.0) if quick" in s for s in found)
    assert any("if quick:" in s for s in found)


def test_registered_figures_differ_by_mode_in_sizes_only():
    # what cannot be rendered in full mode here is compared by its code: every use of
    # `quick` changes a number (a grid size, a tolerance, a dpi), or the figure is listed
    # in QUICK_SAMPLING_ONLY with the reason its quick branch changes the sampling only
    from lamsa.figures.checks import QUICK_SAMPLING_ONLY, quick_branches

    found = {n: quick_branches(f.make) for n, f in registry().items()}
    # (a listed figure whose quick branch became a plain size choice is no harm)
    assert {n for n, b in found.items() if b} <= set(QUICK_SAMPLING_ONLY)
    assert set(QUICK_SAMPLING_ONLY) <= set(found)


#: figures whose full mode renders in seconds (a quarter of a minute at most on a loaded
#: 2-core machine): rendered in both modes and compared drawing against drawing
FULL_AFFORDABLE = (
    "release_beta10_tau0.01_H0.1", "fig2a_phase_regions", "fig2b_phase_boundaries",
    "si_phase_H0", "si_phase_H001", "fig4_efficiency", "si_pessimal", "elastica_shapes",
    "si_release_protocols", "si_airborne_fit", "latch_force_fit", "nonlinear_filmstrip",
)
#: figures whose quick curves may lie further from the full ones, and why
CURVE_TOL_FOR = {
    # N = 16 against 64 segments, frames every 20 against 100 steps: the apex snapshot is
    # another frame of a slightly different rod (2.8 % of the axes measured)
    "nonlinear_filmstrip": 0.04,
}


def _features_of(name, quick, tmp_path, monkeypatch):
    from lamsa.figures.checks import figure_features

    found = []
    orig = Figure.savefig

    def savefig(self, *a, **k):
        found.append(figure_features(self))
        return orig(self, *a, **k)

    monkeypatch.setattr(Figure, "savefig", savefig)
    out = tmp_path / ("quick" if quick else "full")
    out.mkdir()
    registry()[name].make(out, quick)
    monkeypatch.setattr(Figure, "savefig", orig)
    return found


@pytest.mark.slow
@pytest.mark.parametrize("name", FULL_AFFORDABLE)
def test_quick_figure_shows_the_full_figures_features(name, tmp_path, monkeypatch):
    from lamsa.figures.checks import CURVE_TOL, compare_features

    quick = _features_of(name, True, tmp_path, monkeypatch)
    full = _features_of(name, False, tmp_path, monkeypatch)
    assert len(quick) == len(full)
    tol = CURVE_TOL_FOR.get(name, CURVE_TOL)
    assert [p for q, f in zip(quick, full) for p in compare_features(q, f, curve_tol=tol)] == []
