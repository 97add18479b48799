"""Plots of the non-linear rod (beyond the paper): shapes, filmstrip, ledger, comparisons.

Matplotlib only; every function takes results and returns (fig, ax).
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_filmstrip", "plot_ledger", "plot_vs_linear", "animate_jump",
           "plot_linear_validity", "VALIDITY_LEVELS"]

#: the bands of the linear-validity map: |linear_error_percent| within 1 %, 5 %, 20 %
VALIDITY_LEVELS = (1.0, 5.0, 20.0)


def plot_filmstrip(result, n_shots: int = 8, ax=None):
    """Snapshots of the rod from release to apex, offset horizontally, coloured by time."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(10, 4.6))
    else:
        fig = ax.figure
    frames, times = result.frames, result.frame_times
    if len(frames) == 0:
        raise ValueError("the result holds no frames: run nonlinear_jump(..., frame_every=k)")
    # a few shots of the contact phase (release), the rest spread over the flight
    n_c = int(np.searchsorted(times, result.t_jump))
    k_c = min(max(2, n_shots // 3), n_c) if n_c > 0 else 0
    idx_c = np.linspace(0, max(n_c - 1, 0), k_c).round().astype(int) if k_c else []
    idx_f = np.linspace(n_c, len(frames) - 1, max(1, n_shots - k_c)).round().astype(int)
    idx = np.unique(np.concatenate((idx_c, idx_f)).astype(int))
    cmap = plt.get_cmap("viridis")
    top = 0.0
    for k, i in enumerate(idx):
        x, z = frames[i]
        shift = 1.3 * k - x.mean() + 0.5
        phase = "contact" if times[i] < result.t_jump else "flight"
        # every shot is labelled in place (its time, above it): no legend entry needed
        ax.plot(x + shift, z, color=cmap(k / max(1, len(idx) - 1)), lw=2, gid="direct-label")
        ax.plot(x[[0, -1]] + shift, z[[0, -1]], "o", ms=3, color="k", gid="direct-label")
        ax.text(shift + 0.5, float(np.max(z)) + 0.12, f"$T = {times[i]:.3g}$\n{phase}",
                ha="center", va="bottom", fontsize=7)
        top = max(top, float(np.max(z)))
    ax.axhline(0.0, color="0.4", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x/\ell$ (snapshots offset, ends of the rod: dots)")
    ax.set_ylabel(r"$z/\ell$")
    ax.set_title(rf"Non-linear jump: $K = {result.curvature_length:g}$, "
                 rf"$\beta = {result.beta:g}$, $\tau = {result.tau:g}$, "
                 rf"$H = {result.damping:g}$ ($T_{{\rm jump}} = {result.t_jump:.3g}$, "
                 rf"efficiency {result.efficiency_percent:.3g} %)")
    ax.set_ylim(-0.25, top + 0.9)
    return fig, ax


def plot_ledger(result, ax=None):
    """Energy ledger vs time: bending, gravity, kinetic, dissipated, latch work, total."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 4))
    else:
        fig = ax.figure
    led = result.ledger()
    t = led["time"]
    for key, c in (("bending", "C0"), ("gravity", "C1"), ("kinetic", "C2"),
                   ("dissipated", "C3"), ("latch_work", "C4"), ("total", "k")):
        ax.plot(t, led[key], color=c, label=key.replace("_", " "))
    ax.axvline(result.t_jump, color="0.5", ls=":", label="lift-off")
    ax.set_xlabel("T")
    ax.set_ylabel("energy [E I / l]")
    ax.set_title(f"Energy ledger (closes to {result.energy_error:.1e} E0)")
    ax.legend(fontsize=8)
    return fig, ax


def plot_vs_linear(tau, curves: dict, linear: dict | None = None, quantity="efficiency_percent",
                   ax=None):
    """``curves[K] = values`` of ``quantity`` vs ``tau``; ``linear`` the linear theory."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 4))
    else:
        fig = ax.figure
    for i, (K, vals) in enumerate(sorted(curves.items())):
        ax.plot(tau, vals, "o-", ms=3, color=f"C{i}", label=f"non-linear, $K = {K:g}$")
    if linear is not None:
        ax.plot(linear["tau"], linear["values"], "k--", lw=1.5, label="linear theory")
    ax.set_xscale("log")
    ax.set_xlabel(r"release time $\tau$")
    ax.set_ylabel({"efficiency_percent": "efficiency [%]",
                   "t_jump": r"$T_{\rm jump}$"}.get(quantity, quantity))
    ax.legend(fontsize=8)
    return fig, ax


def animate_jump(result, path, fps: int = 24, progress=None):
    """Write a GIF (pillow) or MP4 (ffmpeg) of the stored frames of ``result``.

    The canvas takes the aspect of the motion (equal scales on both axes), the time and
    phase are written above the axes (never over the rod), and ``progress(i, n)`` is
    called after each rendered frame (e.g. a progress bar).
    """
    import matplotlib.pyplot as plt
    from matplotlib import animation

    frames, times = result.frames, result.frame_times
    if len(frames) == 0:
        raise ValueError("the result holds no frames")
    xs, zs = frames[:, 0], frames[:, 1]
    x0, x1 = float(xs.min()) - 0.1, float(xs.max()) + 0.1
    z0, z1 = -0.05, max(float(zs.max()), 0.3) + 0.1
    # the axes box takes the data's aspect (equal scales), widened to at most 1.6 : 1
    # (tall) so that a vertical jump is not a narrow column; the canvas adds a margin
    # for the labels and the title
    if (z1 - z0) / (x1 - x0) > 1.6:
        half, mid = (z1 - z0) / 1.6 / 2, (x0 + x1) / 2
        x0, x1 = mid - half, mid + half
    aspect = (z1 - z0) / (x1 - x0)
    if aspect >= 1.0:
        ax_h = 5.0
        ax_w = ax_h / aspect
    else:
        ax_w = 6.0
        ax_h = max(ax_w * aspect, 1.2)
    fw, fh = max(ax_w + 1.3, 4.2), ax_h + 1.4
    fig = plt.figure(figsize=(fw, fh))
    ax = fig.add_axes((0.9 / fw, 0.6 / fh, ax_w / fw, ax_h / fh))
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_aspect("equal", adjustable="box")
    ax.axhline(0.0, color="0.4", lw=1)
    ax.set_xlabel(r"$x/\ell$")
    ax.set_ylabel(r"$z/\ell$")
    (line,) = ax.plot([], [], lw=2.5, color="C0")
    ax.set_title(rf"$K = {result.curvature_length:g}$, $\beta = {result.beta:g}$, "
                 rf"$\tau = {result.tau:g}$, $H = {result.damping:g}$", fontsize=10, pad=18)
    text = ax.text(0.5, 1.01, "", transform=ax.transAxes, ha="center", va="bottom",
                   fontsize=9)

    def update(i):
        line.set_data(xs[i], zs[i])
        phase = "contact" if times[i] < result.t_jump else "flight"
        text.set_text(f"$T = {times[i]:.3f}$ ({phase})")
        return line, text

    anim = animation.FuncAnimation(fig, update, frames=len(frames), blit=False)
    path = str(path)
    writer = animation.PillowWriter(fps=fps) if path.lower().endswith(".gif") else \
        animation.FFMpegWriter(fps=fps)
    anim.save(path, writer=writer,
              progress_callback=(lambda i, n: progress(i + 1, n)) if progress else None)
    plt.close(fig)
    return fig, ax


def plot_linear_validity(ds, markers=(), ax=None, levels=VALIDITY_LEVELS):
    """Where the linear theory is within 1 %, 5 %, 20 % of the non-linear rod, over (K, tau).

    ``ds``: a map of :func:`lamsa.nonlinear_map.nonlinear_map` (``linear_error_percent``
    over (curvature, tau)).  ``markers``: dicts with ``label``, ``K`` and ``tau`` (None:
    no source value, drawn as a vertical line at K); a K beyond the map is drawn as an
    arrow at its edge.  Draws only; returns (fig, ax).
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap

    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.6))
    else:
        fig = ax.figure
    K = np.asarray(ds["curvature"].values, dtype=float)
    tau = np.asarray(ds["tau"].values, dtype=float)
    err = np.abs(np.asarray(ds["linear_error_percent"].values, dtype=float)).T  # (tau, K)
    bounds = [0.0, *levels, np.inf]
    colors = ["#1a9850", "#a6d96a", "#fee08b", "#d73027"][: len(bounds) - 1]
    cmap = ListedColormap(colors).with_extremes(bad="0.85")
    norm = BoundaryNorm([0.0, *levels, 1e300], cmap.N)
    shown = np.ma.masked_invalid(np.minimum(err, 1e299))
    mesh = ax.pcolormesh(K, tau, shown, cmap=cmap, norm=norm, shading="nearest")
    if K.size > 1 and tau.size > 1:
        ax.contour(K, tau, np.nan_to_num(err, nan=1e300), levels=list(levels), colors="k",
                   linewidths=0.7)
    ax.set_yscale("log")
    ax.set_xlabel(r"$K = l\,|\kappa_0|$")
    ax.set_ylabel(r"release time $\tau$")
    cb = fig.colorbar(mesh, ax=ax, ticks=[0.0, *levels])
    cb.set_label(r"|efficiency error of the linear theory| [%]")
    kmax = float(K.max())
    edge = 0
    for m in markers:
        k, t, label = float(m["K"]), m.get("tau"), str(m["label"])
        if k > kmax:
            ax.annotate(f"{label}: $K = {k:.3g}$, beyond the map \u2192", xy=(0.99, 0.97 - 0.06 * edge),
                        xycoords="axes fraction", ha="right", va="top", fontsize=8,
                        bbox=dict(boxstyle="round", fc="w", ec="0.5", alpha=0.8))
            edge += 1
        elif t is None:
            ax.axvline(k, color="k", ls="--", lw=1.2, gid="direct-label")  # text beside it
            ax.text(k, 0.02, f" {label}: $K = {k:.3g}$ (no $\\tau$ given) ", rotation=90,
                    transform=ax.get_xaxis_transform(), ha="right", va="bottom", fontsize=8,
                    bbox=dict(boxstyle="round", fc="w", ec="none", alpha=0.7))
        else:
            ax.plot([k], [t], "k*", ms=10, gid="direct-label")  # annotated next to it
            ax.annotate(label, (k, t), textcoords="offset points", xytext=(4, 4), fontsize=8)
    beta, H = ds.attrs.get("beta"), ds.attrs.get("damping")
    ax.set_title(rf"linear theory vs non-linear rod, $\beta = {beta:g}$, $H = {H:g}$, "
                 rf"$N = {ds.attrs.get('n_segments')}$ (grey: no linear jump)", fontsize=9)
    return fig, ax
