"""The design figure of ``lamsa design --plot`` (beyond the paper; docs/design.md).

Matplotlib only: draws the data of :func:`lamsa.designer.design_figure_data` (both strips
to scale, their R(T), their objective against the release time); never computes physics.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_design", "save_design_figure"]

STYLE = {"start": dict(color="0.45", ls="--", label="start"),
         "optimum": dict(color="tab:red", ls="-", label="optimum")}


def plot_design(data: dict):
    """(fig, axes): strips to scale [mm], their thickness h(s), R(T) [N vs ms], objective
    vs release time."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 6.0), constrained_layout=True)
    gs = fig.add_gridspec(2, 4, height_ratios=(0.7, 1.0))
    ax_s = fig.add_subplot(gs[0, :3])
    ax_h = fig.add_subplot(gs[0, 3])
    ax_r = fig.add_subplot(gs[1, :2])
    ax_o = fig.add_subplot(gs[1, 2:])
    unit = data["objective_unit"]
    scale = 1e3 if unit == "m" else 1.0
    ounit = "mm" if unit == "m" else unit
    for key in ("start", "optimum"):
        d = data[key]
        st = STYLE[key]
        o = d["outline"]
        px = np.concatenate([o["upper_x"], o["lower_x"][::-1]]) * 1e3
        py = np.concatenate([o["upper_y"], o["lower_y"][::-1]]) * 1e3
        ax_s.fill(px, py, color=st["color"], alpha=0.35 if key == "start" else 0.6, lw=0)
        ax_s.plot(o["x"] * 1e3, o["y"] * 1e3, color=st["color"], ls=st["ls"], lw=0.8,
                  label=f"{st['label']}: {data['objective']} = {d['objective'] * scale:.4g} "
                        f"{ounit}")
        ax_h.plot(np.asarray(o["s"]) * 1e3, np.asarray(o["thickness"]) * 1e3,
                  color=st["color"], ls=st["ls"], label=st["label"])
        r = d["reaction"]
        ax_r.plot(np.asarray(r["t_s"]) * 1e3, r["R_N"], color=st["color"], ls=st["ls"],
                  label=st["label"])
        ax_o.semilogx(np.asarray(d["release_times_s"]) * 1e3,
                      np.asarray(d["objective_vs_release_time"]) * scale, color=st["color"],
                      ls=st["ls"], label=st["label"])
        ax_o.plot([d["release_time_s"] * 1e3], [d["objective"] * scale], "o",
                  color=st["color"])
    ax_s.set_aspect("equal")
    ax_s.set_xlabel("x [mm]")
    ax_s.set_ylabel("y [mm]")
    ax_s.set_title(f"unloaded strips to scale ({data['model']} model)")
    ax_s.legend(loc="upper right", fontsize=8)
    ax_h.set_xlabel("arc length s [mm]")
    ax_h.set_ylabel("thickness h [mm]")
    ax_h.set_title("thickness (not to scale)")
    ax_h.set_ylim(bottom=0.0)
    ax_r.axhline(0.0, color="k", lw=0.6)
    ax_r.set_xlabel("t [ms]")
    ax_r.set_ylabel("end reaction R [N]")
    ax_r.set_title("R(t) until lift-off")
    ax_r.legend(fontsize=8)
    ax_o.set_xlabel("release time [ms]")
    ax_o.set_ylabel(f"{data['objective']} [{ounit}]")
    ax_o.set_title("objective against release time (others fixed)")
    ax_o.legend(fontsize=8)
    return fig, (ax_s, ax_h, ax_r, ax_o)


def save_design_figure(data: dict, path) -> None:
    """Draw and save (the caller writes atomically, e.g. through lamsa.output)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, _ = plot_design(data)
    try:
        fig.savefig(path, dpi=130)
    finally:
        plt.close(fig)
