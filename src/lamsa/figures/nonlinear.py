"""Figures of the non-linear rod (beyond the paper): efficiency and T_jump vs tau for
K = 0.1, 1, 3 against the linear theory, and a filmstrip of one jump."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lamsa.figures import register

# The linear theory is drawn as the K -> 0 limit of the same rod (K = 0.01), which the tests
# show equals the linear modal model to 1e-3; this keeps the figure independent of the
# linear solver's run time and uses the identical discretisation, so the plotted gap between
# the curves is the non-linear effect alone.
_K_LINEAR = 0.01


def _sweep(Ks, taus, beta, H, N):
    from lamsa.core.rod import nonlinear_jump

    out = {}
    for K in Ks:
        res = [nonlinear_jump(K, beta, t, H, n_segments=N, flight=False) for t in taus]
        out[K] = res
    return out


@register("nonlinear_vs_linear", "beyond the paper (non-linear rod, docs/nonlinear.md)",
          "efficiency and T_jump vs tau of the non-linear rod for K = 0.1, 1, 3 vs linear theory")
def nonlinear_vs_linear(outdir: Path, quick: bool) -> list[Path]:
    import matplotlib.pyplot as plt

    from lamsa.plotting.nonlinear import plot_vs_linear

    beta, H = 10.0, 0.0
    N = 16 if quick else 64
    taus = np.logspace(-2, 0, 5 if quick else 17)
    Ks = (0.1, 1.0, 3.0)
    res = _sweep(Ks + (_K_LINEAR,), taus, beta, H, N)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, q in zip(axes, ("efficiency_percent", "t_jump")):
        curves = {K: [getattr(r, q) for r in res[K]] for K in Ks}
        lin = {"tau": taus, "values": [getattr(r, q) for r in res[_K_LINEAR]]}
        plot_vs_linear(taus, curves, lin, quantity=q, ax=ax)
    fig.suptitle(rf"Deep arch vs linear theory ($\beta = {beta:g}$, $H = {H:g}$, "
                 rf"{N} segments)")
    fig.tight_layout()
    path = Path(outdir) / "nonlinear_vs_linear.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


@register("nonlinear_filmstrip", "beyond the paper (non-linear rod, docs/nonlinear.md)",
          "filmstrip of one non-linear jump (K = 3) from release to apex")
def nonlinear_filmstrip(outdir: Path, quick: bool) -> list[Path]:
    import matplotlib.pyplot as plt

    from lamsa.core.rod import nonlinear_jump
    from lamsa.plotting.nonlinear import plot_filmstrip

    N = 16 if quick else 64
    r = nonlinear_jump(3.0, 10.0, 0.05, 0.0, n_segments=N, frame_every=20 if quick else 100)
    fig, ax = plot_filmstrip(r, n_shots=8)
    fig.tight_layout()
    path = Path(outdir) / "nonlinear_filmstrip.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def linear_validity_markers() -> list[dict]:
    """The paper's strip and larva for the linear-validity map: K from :mod:`lamsa.cases`;
    tau None where the case gives no release time (both: the paper prints none)."""
    from lamsa.cases import case

    out = []
    for name, label in (("strip", "strip"), ("larva", "larva")):
        c = case(name)
        tau_s = c.device.get("release_time", "0 s") if c.device else "0 s"
        tau = None
        if not str(tau_s).startswith("0.0 ") and not str(tau_s).startswith("0 "):
            tau = float(str(tau_s).split()[0]) / (c.results["time_scale_ms"] * 1e-3)
        out.append({"label": label, "K": float(c.results["curvature_length"]), "tau": tau})
    return out


def linear_validity_figure(ds):
    """``lamsa phase --model nonlinear --plot``: the (K, tau) map of where the linear theory
    is within 1 %, 5 %, 20 %, with the strip and the larva marked.  Returns (fig, ax)."""
    from lamsa.plotting.nonlinear import plot_linear_validity

    return plot_linear_validity(ds, markers=linear_validity_markers())


@register("linear_validity", "beyond the paper (non-linear rod, docs/nonlinear.md)",
          "(K, tau) map of where the linear theory is within 1 %, 5 %, 20 % of the rod")
def linear_validity(outdir: Path, quick: bool) -> list[Path]:
    """The figure of ``lamsa phase --model nonlinear --plot`` on the map of
    docs/nonlinear.md (K 0.05..6, tau 0.005..0.5 log, beta = 10, H = 0.1), coarser:
    quick 12 x 12 points at N = 32, full 32 x 24 at N = 64, no error estimate (the figure
    draws only linear_error_percent)."""
    import matplotlib.pyplot as plt

    from lamsa.nonlinear_map import nonlinear_map

    K = np.linspace(0.05, 6.0, 12 if quick else 32)
    tau = np.geomspace(0.005, 0.5, 12 if quick else 24)
    ds = nonlinear_map(K, tau, beta=10.0, H=0.1, n_segments=32 if quick else 64,
                       error_estimate=False, progress=False)
    fig, _ = linear_validity_figure(ds)
    fig.tight_layout()
    path = Path(outdir) / "linear_validity.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]
