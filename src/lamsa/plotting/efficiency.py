"""Plots of the efficiency of jumping against release time (main text Fig. 4, SI fig:pessimal).

matplotlib only: takes computed :class:`lamsa.core.shell.efficiency.EfficiencyCurve`
objects (or anything with the same attributes) and returns (fig, ax).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from .colors import h_colors

__all__ = ["plot_efficiency_curves", "plot_pessimal", "damping_colours", "curve_xy"]


def damping_colours(Hs):
    """Dark brown (small H) to yellow (large H), as the paper's Fig. 4: the one colour
    function of H of every lamsa figure (:func:`lamsa.plotting.colors.h_color`)."""
    return h_colors(sorted(set(float(h) for h in Hs)))


def curve_xy(curve):
    """(tau, efficiency) of the jumping samples with NaN breaks at every discontinuity, so a
    line is not drawn across a jump of T_jump (beyond the paper)."""
    t, e = np.asarray(curve.tau, float), np.asarray(curve.efficiency_percent, float).copy()
    e[~np.asarray(curve.jumped, bool)] = np.nan
    cuts = {d.tau_low for d in getattr(curve, "discontinuities", ())}
    xs, ys = [], []
    for ti, ei in zip(t, e):
        xs.append(ti)
        ys.append(ei)
        if ti in cuts:
            xs.append(ti)
            ys.append(np.nan)
    return np.array(xs), np.array(ys)


def plot_efficiency_curves(curves, *, pessimal=None, comparison=(), limits=None, ax=None,
                           title=r"Efficiency of jumping $\mathcal{E}(\tau)$"):
    """Main text Fig. 4: efficiency [%] against tau, beta = 1 solid, other beta dashed.

    Parameters
    ----------
    curves : sequence of EfficiencyCurve
    pessimal : sequence of sequences of float, optional
        Found pessimal tau per curve (drawn as open circles).
    comparison : sequence of (label, tau, efficiency [%], marker)
        Measured points with a source (tau <= the axis minimum is drawn at the left edge).
    limits : sequence of (beta, H, value [%], error [%]), optional
        tau -> 0+ limits, drawn as ticks at the left edge.
    """
    fig, ax = plt.subplots(figsize=(9.6, 4.8), constrained_layout=True) if ax is None else (
        ax.figure, ax)
    cols = damping_colours([c.H for c in curves])
    betas = sorted({float(c.beta) for c in curves})
    styles = {b: ("-" if i == 0 else ("--" if i == 1 else ":")) for i, b in enumerate(betas)}
    tmin = min(float(np.min(c.tau[c.tau > 0])) for c in curves)
    has_pessimal = False
    for i, c in enumerate(curves):
        x, y = curve_xy(c)
        ax.plot(x, y, styles[float(c.beta)], color=cols[float(c.H)], lw=1.6,
                label=rf"$\beta={c.beta:g},\ H={c.H:g}$")
        if pessimal is not None and len(pessimal[i]):
            pt = np.asarray(pessimal[i], float)
            pe = np.interp(pt, c.tau, c.efficiency_percent)
            ax.plot(pt, pe, "o", color=cols[float(c.H)], mfc="none", ms=5, mew=1.2)
            has_pessimal = True
    for label, tau, eff, marker in comparison:
        x = tau if tau > tmin else tmin
        ax.plot([x], [eff], marker, color="k", ms=8, zorder=5, label=label)
    if limits:
        for beta, H, val, err in limits:
            ax.errorbar([tmin * 0.8], [val], yerr=[[err], [err]] if np.isfinite(err) else None,
                        fmt=">", color=cols.get(float(H), "grey"), ms=5,
                        mfc="none" if styles.get(float(beta)) != "-" else None)
    ax.set_xscale("log")
    ax.set_yscale("log")
    jumped = [e for c in curves for e, j in zip(np.asarray(c.efficiency_percent, float),
                                                np.asarray(c.jumped, bool))
              if j and np.isfinite(e) and e > 0]
    if not jumped:
        # nothing to draw on the log axes (no curve jumped at its computed tau): matplotlib
        # refused to save the figure ("Data cannot be log-scaled", fuzz finding, issue 17)
        tmax = max(float(np.max(c.tau)) for c in curves)
        ax.set_xlim(tmin / 2, tmax * 2 if tmax > tmin else tmin * 2)
        ax.set_ylim(1e-3, 1e2)
        ax.text(0.5, 0.5, "no jump at the computed release times", transform=ax.transAxes,
                ha="center", va="center", color="0.4")
    ax.set_xlabel(r"release time $\tau$")
    ax.set_ylabel(r"efficiency $\mathcal{E} = 100\,K_{\rm trans}/E_0$ [%]")
    ax.set_title(title)
    ax.grid(True, which="major", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if has_pessimal:
        handles.append(Line2D([], [], ls="none", marker="o", mfc="none", color="0.3", ms=5,
                              mew=1.2))
        labels.append(r"pessimal $\tau$ (local minimum found)")
    # outside the axes: inside, it hides the small-efficiency ends of the curves
    ax.legend(handles, labels, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              framealpha=0.9)
    return fig, ax


def plot_pessimal(curves, *, found, predicted, predicted_paper=None, axes=None):
    """SI fig:pessimal: one panel per curve, predicted pessimal tau as dashed lines.

    Parameters
    ----------
    curves : sequence of EfficiencyCurve
    found : sequence of sequences of float
        Pessimal tau found on each curve (red circles).
    predicted : sequence of sequences of float
        Re-derived predictions (dashed lines).
    predicted_paper : sequence of sequences of float, optional
        SI eq:pessimal as printed (dotted lines).
    """
    n = len(curves)
    if axes is None:
        fig, axes = plt.subplots(n, 1, figsize=(8.0, 3.0 * n + 0.6), constrained_layout=True)
    axes = np.atleast_1d(axes)
    fig = axes[0].figure
    for i, (ax, c) in enumerate(zip(axes, curves)):
        x, y = curve_xy(c)
        ax.plot(x, y, "-", color="#5a3a1a", lw=1.4, label=r"$\mathcal{E}(\tau)$ (converged)")
        for j, t in enumerate(predicted[i]):
            ax.axvline(t, ls="--", color="#1f77b4", lw=0.9,
                       label=r"predicted pessimal $\tau$ (SI pessimal condition, re-derived)" if j == 0 else None)
        if predicted_paper is not None:
            for j, t in enumerate(predicted_paper[i]):
                ax.axvline(t, ls=":", color="#2ca02c", lw=0.9,
                           label="SI pessimal condition as printed" if j == 0 else None)
        if len(found[i]):
            ft = np.asarray(found[i], float)
            ax.plot(ft, np.interp(ft, c.tau, c.efficiency_percent), "o", color="#d62728", ms=4,
                    mfc="none", label="local minima found")
        ax.set_yscale("log")
        ax.set_xlabel(r"release time $\tau$")
        ax.set_ylabel(r"$\mathcal{E}$ [%]")
        panel = "AB"[i] if n <= 2 else str(i + 1)
        ax.set_title(rf"({panel}) $\beta={c.beta:g}$, $H={c.H:g}$", fontsize=10)
        ax.grid(True, alpha=0.3)
    # one legend for every panel, below them (inside, it hides the vertical lines)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2,
               fontsize=8, frameon=False)
    fig.suptitle("Pessimal release times")
    return fig, axes
