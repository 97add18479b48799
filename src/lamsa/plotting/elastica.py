"""Plots of the latched elastica: force and energy against natural curvature, shapes.

matplotlib only; every function takes precomputed arrays/results and returns (fig, ax).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_curves_vs_curvature", "plot_shapes"]

_STYLES = ("-", "--", "-.", ":")


def plot_curves_vs_curvature(curves, *, ylabel: str, title: str, xlabel=None, markers=None,
                             hlines=None, hlines_label=None, vlines=None, negative_below=None,
                             ax=None):
    """Linear (red) and non-linear (blue) curves against natural curvature.

    Parameters
    ----------
    curves : list of dict
        Each ``{"label", "kappa", "linear", "nonlinear"}`` (arrays; NaN where no solution).
        Line style cycles solid, dashed, dot-dashed (Fig. 3 of the paper); the legend
        names colours (model) and line styles (``label``) separately.
    markers : list of dict, optional
        ``{"x", "y", "marker", "label"}`` grey symbols (SI energy figure).
    hlines : list of float, optional
        Horizontal dashed reference lines (one legend entry ``hlines_label``).
    vlines : list of (float, str), optional
        Vertical dotted reference lines and their legend labels.
    negative_below : (float, str), optional
        Shade kappa below this value, with its legend label (e.g. where the linear latch
        force changes sign).
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if ax is None:
        fig, ax = plt.subplots(figsize=(9.6, 4.6), constrained_layout=True)
    else:
        fig = ax.figure
    handles = [Line2D([], [], color="tab:red", lw=1.8, label="linearized theory"),
               Line2D([], [], color="tab:blue", lw=1.8, label="non-linear model")]
    for i, c in enumerate(curves):
        ls = _STYLES[i % len(_STYLES)]
        ax.plot(c["kappa"], c["linear"], color="tab:red", ls=ls, lw=1.8)
        ax.plot(c["kappa"], c["nonlinear"], color="tab:blue", ls=ls, lw=1.8)
        handles.append(Line2D([], [], color="0.2", ls=ls, lw=1.5, label=c["label"]))
    for m in markers or []:
        (h,) = ax.plot(m["x"], m["y"], ls="none", marker=m["marker"], color="0.45", ms=8,
                       label=m.get("label"))
        handles.append(h)
    for k, y in enumerate(hlines or []):
        h = ax.axhline(y, color="0.6", ls="--", lw=0.8, label=hlines_label)
        if k == 0 and hlines_label:
            handles.append(h)
    for x, label in vlines or []:
        handles.append(ax.axvline(x, color="0.35", ls=":", lw=1.2, label=label))
    if negative_below is not None:
        x, label = negative_below
        ax.axvspan(0.0, x, color="0.88", zorder=0)
        handles.append(Patch(color="0.88", label=label))
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlim(left=0.0)
    ax.set_xlabel(xlabel or r"natural curvature $|\kappa_0|$ [mm$^{-1}$]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    # beside the axes: inside, it hides the curves or the horizontal reference lines
    ax.legend(handles=handles, fontsize=8.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig, ax


def plot_shapes(states, *, title: str = "Latched elastica shapes", ax=None):
    """Latched shapes z(x) (units of l) for several states, coloured by K.

    The strip is long and flat, so the vertical axis is stretched (its factor is written
    on the axis label) and the legend sits beside the axes, not over the curves.
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(8.4, 3.6), constrained_layout=True)
    else:
        fig = ax.figure
    cmap = plt.get_cmap("viridis")
    n = max(1, len(states) - 1)
    zmax = 0.0
    for i, st in enumerate(states):
        if not st.exists:
            continue
        ax.plot(st.x - st.x[len(st.x) // 2], st.z, color=cmap(0.9 * i / n), lw=1.8,
                label=rf"$K={st.curvature_length:.3g}$, $|F_0|={st.pressing_force:.3g}$")
        zmax = max(zmax, float(np.nanmax(st.z)))
    ax.axhline(0.0, color="k", lw=1.0)
    ax.set_title(title)
    if zmax > 0:
        ax.set_ylim(-0.08 * zmax, 1.15 * zmax)
    ax.set_xlabel(r"$x/\ell$ (from the latch at the centre)")
    ax.set_ylabel(r"$z/\ell$")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              title=r"$K = \ell|\kappa_0|$")
    fig.draw_without_rendering()  # lay out, to measure the axes
    box = ax.get_window_extent()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    stretch = (box.height / (y1 - y0)) / (box.width / (x1 - x0))
    if stretch > 1.25:
        ax.set_ylabel(rf"$z/\ell$ (vertical scale $\times{stretch:.2g}$)")
    ax.set_title(title)
    return fig, ax


def _finite(a):
    a = np.asarray(a, float)
    return a[np.isfinite(a)]
