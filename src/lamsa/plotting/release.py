"""Plots of one release: R(T) up to lift-off and snapshots of Z(X, T).  Never solves physics."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt


def plot_release(T, R, X, Z_snapshots, T_snapshots, *, t_jump=None, title=None):
    """Two panels: the end reaction R(T) (lift-off marked) and the shape at several times.

    Parameters are plain arrays computed by the caller: ``T``, ``R`` (same length),
    ``X`` and ``Z_snapshots`` (shape (len(T_snapshots), len(X))).  Returns (fig, axes).
    """
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.4), constrained_layout=True)
    ax1.plot(T, R, color="#1f4e79", lw=1.6, label=r"$R(T)$")
    ax1.axhline(0, color="0.4", lw=0.8)
    if t_jump is not None and math.isfinite(t_jump):
        ax1.axvline(t_jump, color="#c0392b", ls="--", lw=1.2,
                    label=rf"lift-off, $T_{{\rm jump}} = {t_jump:.4g}$")
        # the dot marks where the dashed lift-off line meets R = 0 (same legend entry)
        ax1.plot([t_jump], [0], "o", color="#c0392b", gid="direct-label")
    # below the axes: inside, it covers R(T) wherever it is placed
    ax1.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
    ax1.set_xlabel("time $T$")
    ax1.set_ylabel("end reaction $R(T) = Z_{XXX}(0, T)$")
    ax1.set_title("reaction of the substrate")
    cmap = plt.get_cmap("viridis")
    n = len(T_snapshots)
    for i, (t, z) in enumerate(zip(T_snapshots, Z_snapshots)):
        ax2.plot(X, z, color=cmap(i / max(n - 1, 1)), lw=1.4, label=f"$T$ = {t:.3g}")
    ax2.axhline(0, color="0.4", lw=0.8)
    ax2.set_xlabel("position $X$")
    ax2.set_ylabel("shape $Z(X, T)$")
    ax2.set_title("shape during release")
    ax2.legend(fontsize=8, frameon=False, ncol=3, loc="upper center",
               bbox_to_anchor=(0.5, -0.16))
    if title:
        fig.suptitle(title)
    return fig, (ax1, ax2)
