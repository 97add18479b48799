"""Figure of the airborne fit: a(t) data and the fitted damped mode (SI fig:airborne).

Matplotlib only: takes a :class:`lamsa.fitting.FitResult`, returns (fig, ax).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_airborne_fit"]


def plot_airborne_fit(fit, *, ax=None, simulated: bool = False, truth=None,
                      title: str | None = None):
    """Plot a(t) (points), the fitted fundamental mode (line) and its envelope.

    Reproduces SI fig:airborne ("Fitting the amplitude a(t) in the experiments with the
    fundamental mode of the linearized theory").

    Parameters
    ----------
    fit : lamsa.fitting.FitResult
        The fit; its ``t`` [s] and ``a`` [1/m] are the data.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure otherwise.
    simulated : bool
        Label the data as simulated (required whenever it is).
    truth : float, optional
        The true H of simulated data, shown in the legend box.
    title : str, optional
        Title; a default names the fit.

    Returns
    -------
    (fig, ax)
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 4.2), layout="constrained")
    else:
        fig = ax.figure
    t_ms = 1e3 * (fit.t - fit.t_ref)
    fine = np.linspace(fit.t[0], fit.t[-1], max(2000, 20 * fit.t.size))
    fine_ms = 1e3 * (fine - fit.t_ref)
    lo, hi = fit.envelope(fine)
    data_label = "simulated tracks (not an experiment)" if simulated else "tracked data"
    ax.plot(t_ms, fit.a, "o", ms=3.2, color="0.35", mfc="white", mew=0.8, label=data_label,
            zorder=2)
    ax.plot(fine_ms, fit.model(fine), "-", color="#c0392b", lw=1.4,
            label=r"fit: $a_{eq}+e^{-\lambda t}[B\cos\omega t + C\sin\omega t]$", zorder=3)
    ax.fill_between(fine_ms, lo, hi, color="#c0392b", alpha=0.08, lw=0, zorder=1)
    ax.plot(fine_ms, lo, "--", color="#c0392b", lw=0.7, alpha=0.7)
    ax.plot(fine_ms, hi, "--", color="#c0392b", lw=0.7, alpha=0.7,
            label=r"envelope $a_{eq}\pm A e^{-\lambda t}$")
    ax.axhline(fit.offset, color="#2c7fb8", lw=0.9, ls=":", label=r"equilibrium $a_{eq}$")
    lines = [
        rf"$H = {fit.H:.4g} \pm {fit.H_stderr:.2g}$",
        rf"$\lambda = {fit.decay_rate:.4g}$ s$^{{-1}}$, $f = {fit.frequency_hz:.4g}$ Hz",
    ]
    if fit.H_from_time_scale is not None:
        lines.append(rf"$2\lambda t_s = {fit.H_from_time_scale:.4g}$ ($t_s$ = "
                     rf"{1e3 * fit.time_scale:.3g} ms)")
    if truth is not None:
        lines.append(rf"true $H = {truth:g}$")
    ax.text(0.98, 0.97, "\n".join(lines), transform=ax.transAxes, ha="right", va="top",
            fontsize=9, bbox=dict(boxstyle="round", fc="white", ec="0.8", alpha=0.9))
    ax.set_xlabel(r"time since first frame $t$ [ms]")
    ax.set_ylabel(r"amplitude $a = d_z / d_x^2$ [m$^{-1}$]")
    ax.set_title(title or ("Airborne oscillation: damped fundamental free-free mode"
                           + (" (simulated data)" if simulated else "")))
    span = float(np.max(hi) - np.min(lo))
    ax.set_ylim(float(np.min(lo)) - 0.45 * span, float(np.max(hi)) + 0.12 * span)
    ax.legend(loc="lower right", ncols=2, fontsize=8, framealpha=0.9)
    ax.grid(alpha=0.25)
    return fig, ax
