"""Phase diagrams of the linear shell (SI Fig. phase, main-text Fig. 2); matplotlib only."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_phase_slice", "plot_jump_regions", "plot_boundaries"]

#: colours of the damping values (same in panels A and B of Fig. 2)
H_COLORS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02")

TAU_SLOPE = 24.0 / math.pi**3  # SI eq:tauboundary (kept here so plotting needs no core)
BETA_CRIT = (5.0 + 2.0 * math.pi) / (4.0 * (12.0 + math.pi))  # SI eq:betacrit


def _axes(ax):
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.8), constrained_layout=True)
    return ax.figure, ax


def plot_phase_slice(ds, damping: float, ax=None, markers: bool | None = None):
    """One H slice of a sweep: jumps coloured by T_jump/T1, failures as grey stars, the
    asymptotic boundary 24 beta/pi^3 dashed (SI Fig. phase)."""
    fig, ax = _axes(ax)
    sl = ds.sel(damping=damping, method="nearest")
    beta, tau = sl["beta"].values, sl["tau"].values
    J = sl["jumped"].values
    ratio = sl["t_jump_over_T1"].values
    if markers is None:
        markers = beta.size * tau.size <= 3000
    ax.contourf(beta, tau, J.T.astype(float), levels=[0.5, 1.5], colors=["#c7e9c0"], alpha=0.6)
    if markers:
        B, Tt = np.meshgrid(beta, tau, indexing="ij")
        sc = ax.scatter(B[J], Tt[J], c=ratio[J], s=12, cmap="viridis", zorder=3)
        ax.scatter(B[~J], Tt[~J], marker="*", s=14, color="0.6", zorder=2, label="no jump")
    else:
        masked = np.ma.masked_invalid(np.where(J, ratio, np.nan)).T
        sc = ax.pcolormesh(beta, tau, masked, cmap="viridis", shading="auto")
    fig.colorbar(sc, ax=ax, label=r"$T_{\rm jump}/T_1$")
    bb = np.linspace(0, beta.max(), 100)
    ax.plot(bb, TAU_SLOPE * bb, "--", color="tab:blue", label=r"$\tau = 24\beta/\pi^3$")
    ax.set_xlim(beta.min(), beta.max())
    ax.set_ylim(tau.min(), tau.max())
    ax.set_xlabel(r"$\beta$")
    ax.set_ylabel(r"$\tau$")
    ax.set_title(rf"Phase diagram, $H = {float(sl['damping']):g}$")
    ax.legend(loc="upper left", fontsize=8)
    return fig, ax


def plot_jump_regions(ds, ax=None):
    """Jumping region in (beta, tau) for every H of a sweep, one contour each (Fig. 2A)."""
    fig, ax = _axes(ax)
    beta, tau = ds["beta"].values, ds["tau"].values
    for k, H in enumerate(ds["damping"].values):
        J = ds["jumped"].sel(damping=H).values.astype(float)
        col = H_COLORS[k % len(H_COLORS)]
        ax.contourf(beta, tau, J.T, levels=[0.5, 1.5], colors=[col], alpha=0.18)
        ax.contour(beta, tau, J.T, levels=[0.5], colors=[col], linewidths=1.6)
        ax.plot([], [], color=col, label=f"$H = {H:g}$")
    bb = np.linspace(0, beta.max(), 100)
    ax.plot(bb, TAU_SLOPE * bb, "k--", lw=1, label=r"$24\beta/\pi^3$")
    ax.set_xlim(beta.min(), beta.max())
    ax.set_ylim(tau.min(), tau.max())
    ax.set_xlabel(r"$\beta$")
    ax.set_ylabel(r"$\tau$")
    ax.set_title("Jumping region (inside each curve) for several damping values")
    ax.legend(fontsize=8, loc="upper left")
    return fig, ax


def plot_boundaries(results, ax=None):
    """Phase boundaries tau_boundary(beta) at small (beta, tau) for several H (Fig. 2B).

    ``results``: {H: dict from :func:`lamsa.sweep.boundary`}.
    """
    fig, ax = _axes(ax)
    bmax = 0.0
    for k, (H, res) in enumerate(results.items()):
        b = np.asarray(res["beta"], dtype=float)
        t = np.asarray(res["tau_boundary"], dtype=float)
        ax.plot(b, t, "o-", ms=3, color=H_COLORS[k % len(H_COLORS)], label=f"$H = {H:g}$")
        bmax = max(bmax, b.max())
    bb = np.linspace(0, bmax, 100)
    ax.plot(bb, TAU_SLOPE * bb, "k--", lw=1, label=r"$24\beta/\pi^3$ (SI eq:tauboundary)")
    ax.axvline(BETA_CRIT, color="0.3", ls=":", label=r"$\beta_{\rm crit} \approx 0.186$")
    ax.axvline(5 / 48, color="0.6", ls="-.", lw=1, label=r"$5/48$")
    ax.set_xlim(0, bmax)
    ax.set_ylim(bottom=0)
    ax.set_xlabel(r"$\beta$")
    ax.set_ylabel(r"largest jumping $\tau$")
    ax.set_title("Phase boundaries at small $(\\beta, \\tau)$")
    ax.legend(fontsize=8)
    return fig, ax
