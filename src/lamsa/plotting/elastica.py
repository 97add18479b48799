"""Plots of the latched elastica: force and energy against natural curvature, shapes.

matplotlib only; every function takes precomputed arrays/results and returns (fig, ax).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_curves_vs_curvature", "plot_shapes"]

_STYLES = ("-", "--", "-.", ":")


def plot_curves_vs_curvature(curves, *, ylabel: str, title: str, xlabel=None, markers=None,
                             hlines=None, ax=None):
    """Linear (red) and non-linear (blue) curves against natural curvature.

    Parameters
    ----------
    curves : list of dict
        Each ``{"label", "kappa", "linear", "nonlinear"}`` (arrays; NaN where no solution).
        Line style cycles solid, dashed, dot-dashed (Fig. 3 of the paper).
    markers : list of dict, optional
        ``{"x", "y", "marker", "label"}`` grey symbols (SI energy figure).
    hlines : list of float, optional
        Horizontal dashed reference lines.
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    else:
        fig = ax.figure
    for i, c in enumerate(curves):
        ls = _STYLES[i % len(_STYLES)]
        ax.plot(c["kappa"], c["linear"], color="tab:red", ls=ls, lw=1.8,
                label=f"linear, {c['label']}")
        ax.plot(c["kappa"], c["nonlinear"], color="tab:blue", ls=ls, lw=1.8,
                label=f"non-linear, {c['label']}")
    for m in markers or []:
        ax.plot(m["x"], m["y"], ls="none", marker=m["marker"], color="0.45", ms=8,
                label=m.get("label"))
    for y in hlines or []:
        ax.axhline(y, color="0.6", ls="--", lw=0.8)
    ax.set_xlabel(xlabel or r"natural curvature $|\kappa_0|$ [mm$^{-1}$]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return fig, ax


def plot_shapes(states, *, title: str = "Latched elastica shapes", ax=None):
    """Latched shapes z(x) (units of l) for several states, coloured by K."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 3.6), constrained_layout=True)
    else:
        fig = ax.figure
    cmap = plt.get_cmap("viridis")
    n = max(1, len(states) - 1)
    for i, st in enumerate(states):
        if not st.exists:
            continue
        ax.plot(st.x - st.x[len(st.x) // 2], st.z, color=cmap(i / n),
                label=rf"$K={st.curvature_length:.3g}$, $|F_0|={st.pressing_force:.3g}$")
    ax.axhline(0.0, color="k", lw=1.0)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x/\ell$ (from the latch)")
    ax.set_ylabel(r"$z/\ell$")
    ax.set_title(title)
    ax.legend(fontsize=7)
    return fig, ax


def _finite(a):
    a = np.asarray(a, float)
    return a[np.isfinite(a)]
