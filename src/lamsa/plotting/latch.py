"""Plots of the latch mechanism (matplotlib only; takes computed results, returns (fig, ax)).

``plot_latch_zone``: the LaMSA "zone" map, take-off velocity over motor force x latch
radius, for several bodies side by side; ``plot_latch_force_fit``: the force F(T)/F0 a real
latch produced against its fitted prescribed releases (docs/latch.md).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_latch_zone", "plot_latch_force_fit"]

#: colour-bar labels of the zone map's variables (dimensionless, docs/latch.md)
_LABELS = {"takeoff_velocity": r"take-off velocity $V$ (dimensionless)"}


def plot_latch_zone(maps: dict, *, variable: str = "takeoff_velocity"):
    """Heat maps of ``variable`` over (latch_radius, motor_force), one panel per body.

    Parameters
    ----------
    maps : dict
        {panel title: xarray.Dataset from :func:`lamsa.latch.zone_map`}.
    variable : str
        Dataset variable to colour (default the take-off velocity).
    """
    fig, axes = plt.subplots(1, len(maps), figsize=(5.0 * len(maps), 4.0),
                             constrained_layout=True, squeeze=False)
    for ax, (title, ds) in zip(axes[0], maps.items()):
        F = ds["motor_force"].values
        R = ds["latch_radius"].values
        Z = np.ma.masked_invalid(ds[variable].values)
        # cell edges half-way in log between samples (the axes are logarithmic)
        mesh = ax.pcolormesh(_log_edges(R), _log_edges(F), Z, shading="flat", cmap="viridis")
        stuck = ds["stuck"].values
        if stuck.any():
            ax.contourf(R, F, stuck.astype(float), levels=[0.5, 1.5], colors="none",
                        hatches=["xx"])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("latch radius $R$")
        ax.set_ylabel("motor force $F_m/F_0$")
        ax.set_title(title)
        fig.colorbar(mesh, ax=ax, label=_LABELS.get(variable, variable.replace("_", " ")))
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
    fig, ax = plt.subplots(figsize=(8.4, 3.6), constrained_layout=True)
    ax.plot(T, f, color="k", lw=2.5, label="latch (coupled)")
    styles = ["--", ":", "-."]
    for (label, (tf, ff)), ls in zip(fits.items(), styles * 3):
        ax.plot(tf, ff, ls=ls, lw=1.8, label=label)
    ax.axvline(t_end, color="0.6", lw=1, label="unlatched")
    ax.set_xlabel("$T$")
    ax.set_ylabel("$F/F_0$")
    ax.set_xlim(0, 2 * t_end)
    ax.set_ylim(-0.02, 1.05)
    if title:
        ax.set_title(title)
    ax.legend(frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the curves
    return fig, ax
