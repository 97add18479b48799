"""Plots of the latch mechanism (matplotlib only; takes computed results, returns (fig, ax)).

``plot_latch_zone``: the LaMSA "zone" map, take-off velocity over motor force x latch
radius, for several bodies side by side; ``plot_latch_force_fit``: the force F(T)/F0 a real
latch produced against its fitted prescribed releases (docs/latch.md).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

__all__ = ["plot_latch_zone", "plot_latch_force_fit"]


def plot_latch_zone(maps: dict, *, variable: str = "takeoff_velocity",
                    colorbar_label: str = r"take-off velocity $V/v_s$",
                    stuck_force: float | None = None, note: str = ""):
    """Heat maps of ``variable`` over (latch_radius, motor_force), one panel per body.

    Each computed point is one cell (log axes, cells centred on the points, whose number
    is in the panel's corner), thin contours of ``variable`` on top; grey cells are stuck
    latches.

    Parameters
    ----------
    maps : dict
        {panel title (mathtext allowed): xarray.Dataset from :func:`lamsa.latch.zone_map`}.
    variable : str
        Dataset variable to colour (default the take-off velocity).
    colorbar_label : str
        Label of each colour bar.
    stuck_force : float, optional
        Closed-form stuck boundary F_m/F_0 = tan(phi - theta0) (computed by the caller),
        drawn as a dashed line.
    note : str
        Text under the panels (the groups and units).
    """
    fig, axes = plt.subplots(1, len(maps), figsize=(5.6 * len(maps), 5.4 if note else 4.6),
                             constrained_layout=True, squeeze=False)
    if note:
        # room under the panels for the note (inside the canvas)
        fig.get_layout_engine().set(rect=(0.0, 0.14, 1.0, 0.86))
    for ax, (title, ds) in zip(axes[0], maps.items()):
        F = ds["motor_force"].values
        R = ds["latch_radius"].values
        stuck = ds["stuck"].values
        Z = np.ma.masked_where(stuck | ~np.isfinite(ds[variable].values), ds[variable].values)
        # cell edges half-way in log between samples (the axes are logarithmic)
        eR, eF = _log_edges(R), _log_edges(F)
        mesh = ax.pcolormesh(eR, eF, Z, shading="flat", cmap="viridis")
        if min(F.size, R.size) >= 3 and np.ptp(Z.filled(np.nan)[~Z.mask]) > 0:
            ax.contour(R, F, Z, levels=6, colors="w", linewidths=0.6, alpha=0.8)
        if stuck.any():
            ax.pcolormesh(eR, eF, np.ma.masked_where(~stuck, np.ones(stuck.shape)),
                          shading="flat", cmap=ListedColormap(["0.82"]), vmin=0, vmax=2)
        if stuck_force is not None and F.min() < stuck_force < F.max():
            line = ax.axhline(stuck_force, color="w", ls="--", lw=1.2)
            line.set_gid("direct-label")  # labelled in place by the text below
            ax.text(R.min(), stuck_force, r" grey, below: stuck ($F_m/F_0 \leq \mu$)",
                    color="w", va="bottom", ha="left", fontsize=8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"latch radius $R/L$")
        ax.set_ylabel(r"motor stall force $F_m/F_0$")
        ax.set_title(title, fontsize=10)
        ax.text(0.98, 0.02, f"{F.size} x {R.size} runs", transform=ax.transAxes,
                ha="right", va="bottom", color="0.25", fontsize=7)
        fig.colorbar(mesh, ax=ax, label=colorbar_label)
    if note:
        fig.text(0.5, 0.01, note, ha="center", va="bottom", fontsize=8)
    return fig, axes[0]


def _log_edges(v):
    """Cell edges of log-spaced (positive, increasing) samples: geometric mid-points."""
    v = np.asarray(v, dtype=float)
    if v.size < 2:
        return np.array([v[0] / 1.5, v[0] * 1.5])
    mid = np.sqrt(v[:-1] * v[1:])
    return np.concatenate(([v[0] ** 2 / mid[0]], mid, [v[-1] ** 2 / mid[-1]]))


def plot_latch_force_fit(T, f, fits: dict, *, t_end: float, title: str = ""):
    """F(T)/F0 produced by a latch and the fitted prescribed releases.

    Parameters
    ----------
    T, f : ndarray
        The produced force (samples).
    fits : dict
        {label: (T, fitted F/F0)}.
    t_end : float
        The unlatching time (marked).
    """
    fig, ax = plt.subplots(figsize=(8.4, 3.8), constrained_layout=True)
    ax.plot(T, f, color="k", lw=2.5, label="latch (coupled, produced)")
    styles = ["--", ":", "-."]
    for (label, (tf, ff)), ls in zip(fits.items(), styles * 3):
        ax.plot(tf, ff, ls=ls, lw=1.8, label=label)
    ax.axvline(t_end, color="0.6", lw=1, label=r"unlatching time $T_u$")
    ax.set_xlabel(r"time $T$ [$t_0$]")
    ax.set_ylabel(r"latch force $F(T)/F_0$")
    ax.set_xlim(0, 2 * t_end)
    ax.set_ylim(-0.02, 1.05)
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(frameon=False, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig, ax
