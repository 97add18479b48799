"""Phase diagrams of the linear shell (SI Fig. phase, main-text Fig. 2); matplotlib only."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .colors import h_color

__all__ = ["plot_phase_slice", "plot_phase_slices", "plot_jump_regions", "plot_boundaries",
           "is_log_spaced"]

TAU_SLOPE = 24.0 / math.pi**3  # SI eq:tauboundary (kept here so plotting needs no core)
BETA_CRIT = (5.0 + 2.0 * math.pi) / (4.0 * (12.0 + math.pi))  # SI eq:betacrit

#: legend text of the asymptotic boundary (words, not the LaTeX label of the SI)
ASYMPTOTE_LABEL = r"asymptotic boundary $\tau = 24\beta/\pi^3$"
JUMP_GREEN = "#c7e9c0"


def is_log_spaced(values) -> bool:
    """True when ``values`` (> 0, >= 3 of them) have a constant ratio, not a constant step."""
    v = np.asarray(values, dtype=float)
    if v.size < 3 or np.any(v <= 0):
        return False
    ratio, step = np.diff(np.log(v)), np.diff(v)
    return bool(np.ptp(ratio) <= 1e-6 * abs(ratio.mean()) and np.ptp(step) > 1e-6 * abs(step).max())


def _axes(ax):
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.8), constrained_layout=True)
    return ax.figure, ax


def _shade_intervals(ax, res, color, alpha=0.6, zorder=0):
    """Fill the jumping tau intervals of a :func:`lamsa.sweep.boundary` result."""
    b = np.asarray(res["beta"], dtype=float)
    ivs = res["intervals"]
    kmax = max([len(iv) for iv in ivs] + [0])
    for k in range(kmax):
        lo = np.array([iv[k][0] if len(iv) > k else np.nan for iv in ivs])
        hi = np.array([iv[k][1] if len(iv) > k else np.nan for iv in ivs])
        ok = np.isfinite(lo) & np.isfinite(hi)
        ax.fill_between(b, np.where(ok, lo, 0), np.where(ok, hi, 0), where=ok, color=color,
                        alpha=alpha, lw=0, zorder=zorder, interpolate=False)


def plot_phase_slice(ds, damping: float, ax=None, markers: bool | None = None, boundary=None,
                     colorbar: bool = True, legend: bool = True, norm=None):
    """One H slice of a sweep (SI Fig. phase).

    Jumps are dots coloured by T_jump/T_1 (T_1 = 2 pi/omega_1, the period of the
    fundamental mode), failed attempts grey stars, the jumping phase shaded green and
    the asymptotic boundary 24 beta/pi^3 (SI eq:tauboundary) dashed blue.  The shading is
    the certified boundary curve when ``boundary`` (a :func:`lamsa.sweep.boundary`
    result for this H) is given, else the grid cells that jumped (never an interpolated
    contour of a 0/1 field, which cuts corners).  Log-spaced axes are drawn on log axes.
    """
    fig, ax = _axes(ax)
    # the slice by position (nearest H), its axes sorted: a list axis may be given in any
    # order (`--damping 1.5,0,0.1`: xarray's nearest selection needs a monotonic index, and
    # pcolormesh's cells need sorted coordinates; fuzz finding, issue 17)
    Hs = np.asarray(ds["damping"].values, dtype=float)
    sl = ds.isel(damping=int(np.argmin(np.abs(Hs - float(damping)))))
    sl = sl.sortby(["beta", "tau"])
    beta, tau = sl["beta"].values, sl["tau"].values
    J = sl["jumped"].values.astype(bool)
    ratio = sl["t_jump_over_T1"].values
    if markers is None:
        markers = beta.size * tau.size <= 3000
    if boundary is not None:
        _shade_intervals(ax, boundary, JUMP_GREEN)
    else:
        ax.pcolormesh(beta, tau, np.where(J, 1.0, np.nan).T, cmap=_single(JUMP_GREEN),
                      shading="nearest", zorder=0)
    if markers:
        B, Tt = np.meshgrid(beta, tau, indexing="ij")
        sc = ax.scatter(B[J], Tt[J], c=ratio[J], s=12, cmap="viridis", norm=norm, zorder=3)
        ax.scatter(B[~J], Tt[~J], marker="*", s=14, color="0.6", zorder=2)
    else:
        masked = np.ma.masked_invalid(np.where(J, ratio, np.nan)).T
        sc = ax.pcolormesh(beta, tau, masked, cmap="viridis", norm=norm, shading="nearest")
    if colorbar:
        fig.colorbar(sc, ax=ax, label=r"$T_{\rm jump}/T_1$,  $T_1 = 2\pi/\omega_1$")
    logx = is_log_spaced(beta)
    bb = (np.geomspace(beta.min(), beta.max(), 200) if logx
          else np.linspace(beta.min(), beta.max(), 200))
    ax.plot(bb, TAU_SLOPE * bb, "--", color="tab:blue", lw=1.5)
    ax.set_xscale("log" if logx else "linear")
    ax.set_yscale("log" if is_log_spaced(tau) else "linear")
    ax.set_xlim(beta.min(), beta.max())
    ax.set_ylim(tau.min(), tau.max())
    ax.set_xlabel(r"elastogravity number $\beta$")
    ax.set_ylabel(r"release time $\tau$")
    ax.set_title(rf"$H = {float(sl['damping']):g}$")
    if legend:
        ax.legend(handles=_slice_handles(markers), loc="upper left", fontsize=8,
                  framealpha=0.9)
    return fig, ax


def _slice_handles(markers: bool):
    """Legend entries of a phase slice: shading, dots (or cells), stars, asymptote."""
    handles = [Patch(color=JUMP_GREEN, label="jumping phase"),
               Line2D([], [], ls="none", marker="o", ms=4, color=plt.cm.viridis(0.5),
                      label=r"jump (colour: $T_{\rm jump}/T_1$)" if markers
                      else r"jump, coloured by $T_{\rm jump}/T_1$"),
               Line2D([], [], ls="none", marker="*", ms=6, color="0.6", label="no jump"),
               Line2D([], [], ls="--", color="tab:blue", label=ASYMPTOTE_LABEL)]
    if not markers:
        handles.pop(2)
    return handles


def plot_phase_slices(ds, boundaries=None, markers: bool | None = None):
    """Every H of a sweep side by side (one :func:`plot_phase_slice` panel each)."""
    Hs = [float(h) for h in ds["damping"].values]
    n = len(Hs)
    ncol = min(n, 3)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol + 1.0, 4.2 * nrow),
                             constrained_layout=True, squeeze=False)
    vals = ds["t_jump_over_T1"].values
    # one colour scale for every panel (the colour bar is shared)
    norm = (Normalize(np.nanmin(vals), np.nanmax(vals)) if np.isfinite(vals).any()
            else Normalize(0.0, 1.0))
    if markers is None:
        markers = ds["beta"].size * ds["tau"].size <= 3000
    for ax, H in zip(axes.flat, Hs):
        plot_phase_slice(ds, H, ax=ax, markers=markers, norm=norm,
                         boundary=(boundaries or {}).get(H), colorbar=False, legend=False)
    # one legend below every panel (inside one, it hides the asymptote or the data)
    fig.legend(handles=_slice_handles(markers), loc="outside lower center", ncol=4,
               fontsize=9, frameon=False)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    mappable = plt.cm.ScalarMappable(norm=norm, cmap="viridis")
    fig.colorbar(mappable, ax=axes[:, -1].tolist(),
                 label=r"$T_{\rm jump}/T_1$,  $T_1 = 2\pi/\omega_1$")
    return fig, axes


def _single(color):
    from matplotlib.colors import ListedColormap

    return ListedColormap([color])


def plot_jump_regions(data, ax=None, beta_range=None, tau_range=None):
    """Jumping region in (beta, tau) for several H (main text Fig. 2A).

    ``data``: {H: :func:`lamsa.sweep.boundary` result} (preferred: the region is drawn
    from the certified boundary curve, its edges bisected to the boundary's tolerance) or
    a sweep Dataset (each H's region edge drawn as the 0.5 contour of ``jumped``, at the
    grid's resolution).  Colours: :func:`lamsa.plotting.colors.h_color`, as in Fig. 2B.
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(9.0, 4.8), constrained_layout=True)
    fig = ax.figure
    if isinstance(data, dict):
        bmin = min(min(r["beta"]) for r in data.values())
        bmax = max(max(r["beta"]) for r in data.values())
        tmax = 0.0
        for H, res in sorted(data.items(), reverse=True):
            col = h_color(H)
            _shade_intervals(ax, res, col, alpha=0.16)
            b = np.asarray(res["beta"], dtype=float)
            for k in range(max(len(iv) for iv in res["intervals"])):
                hi = np.array([iv[k][1] if len(iv) > k else np.nan for iv in res["intervals"]])
                ax.plot(b, hi, color=col, lw=1.8, label=f"$H = {H:g}$" if k == 0 else None)
                tmax = max(tmax, np.nanmax(hi) if np.isfinite(hi).any() else 0)
    else:
        beta, tau = data["beta"].values, data["tau"].values
        bmin, bmax, tmax = beta.min(), beta.max(), tau.max()
        for H in sorted(data["damping"].values, reverse=True):
            J = data["jumped"].sel(damping=H).values.astype(float)
            col = h_color(H)
            ax.contourf(beta, tau, J.T, levels=[0.5, 1.5], colors=[col], alpha=0.16)
            ax.contour(beta, tau, J.T, levels=[0.5], colors=[col], linewidths=1.8)
            ax.plot([], [], color=col, label=f"$H = {H:g}$")
    bmin, bmax = beta_range or (bmin, bmax)
    bb = np.linspace(0, bmax, 100)
    ax.plot(bb, TAU_SLOPE * bb, "k--", lw=1, label=ASYMPTOTE_LABEL)
    ax.set_xlim(bmin, bmax)
    ax.set_ylim(*(tau_range or (0, tmax * 1.02)))
    ax.set_xlabel(r"elastogravity number $\beta$")
    ax.set_ylabel(r"release time $\tau$")
    ax.set_title(r"Jumping region (below each curve) for several damping values $H$")
    _sorted_legend(ax, fontsize=9, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside
    return fig, ax


def _sorted_legend(ax, **kw):
    """Legend with the H entries in increasing H, the reference lines after them."""
    handles, labels = ax.get_legend_handles_labels()

    def key(item):
        lab = item[1]
        if lab.startswith("$H = "):
            return (0, float(lab[5:-1]))
        return (1, 0.0)

    pairs = sorted(zip(handles, labels), key=key)
    ax.legend([p[0] for p in pairs], [p[1] for p in pairs], **kw)


def plot_boundaries(results, ax=None):
    """Phase boundaries tau_boundary(beta) at small (beta, tau) for several H (Fig. 2B).

    ``results``: {H: dict from :func:`lamsa.sweep.boundary`}.  Colours as Fig. 2A
    (:func:`lamsa.plotting.colors.h_color`).
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(9.0, 4.8), constrained_layout=True)
    fig = ax.figure
    bmax = 0.0
    for H, res in sorted(results.items()):
        b = np.asarray(res["beta"], dtype=float)
        t = np.asarray(res["tau_boundary"], dtype=float)
        ax.plot(b, t, "o-", ms=3.5, lw=1.4, color=h_color(H), label=f"$H = {H:g}$")
        bmax = max(bmax, b.max())
    bb = np.linspace(0, bmax, 100)
    ax.plot(bb, TAU_SLOPE * bb, "k--", lw=1, label=ASYMPTOTE_LABEL)
    ax.axvline(BETA_CRIT, color="0.3", ls=":",
               label=r"asymptotic minimal $\beta_{\rm crit} \approx 0.186$")
    ax.axvline(5 / 48, color="0.6", ls="-.", lw=1,
               label=r"first estimate $\beta_{\rm crit} = 5/48$")
    ax.set_xlim(0, bmax)
    ax.set_ylim(bottom=0)
    ax.set_xlabel(r"elastogravity number $\beta$")
    ax.set_ylabel(r"largest jumping release time $\tau$")
    ax.set_title(r"Phase boundaries at small $(\beta, \tau)$")
    # beside the axes: inside, it hides the vertical beta_crit lines
    ax.legend(fontsize=9, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig, ax
