"""Figures of the latch mechanism (beyond the paper; docs/latch.md).

``latch_zone``: the LaMSA "zone" map (take-off velocity over motor force x latch radius)
for the point mass on a spring and for the linear shell side by side;
``latch_force_fit``: F(T)/F0 of a real (parabolic) latch against its fitted exponential,
linear and cosine releases.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import register

ZONE_FORCES = (0.15, 10.0)
ZONE_RADII = (0.01, 1.0)


def zone_data(n: int, dt: float = 1e-2):
    """{title: Dataset} of the zone maps on an n x n log grid (both bodies, defaults of
    docs/latch.md: parabolic latch, M = 1, mu = 0.1, V_max = 1)."""
    from lamsa.latch import make_body, zone_map

    F = np.geomspace(*ZONE_FORCES, n)
    R = np.geomspace(*ZONE_RADII, n)
    return {
        r"point mass on a spring ($\beta = 5$, $\Gamma = 0.1$)":
            zone_map(make_body("massspring"), F, R, dt=dt),
        r"linear shell ($\beta = 1$, $H = 0.1$)": zone_map(make_body("shell"), F, R, dt=dt),
    }


@register("latch_zone", "beyond the paper (LaMSA template 'zone' plot)")
def latch_zone(outdir: Path, quick: bool) -> list[Path]:
    """Take-off velocity over motor force x latch radius, point mass and shell."""
    from lamsa.plotting.latch import plot_latch_zone

    maps = zone_data(3 if quick else 12)
    fig, _ = plot_latch_zone(maps)
    path = Path(outdir) / "latch_zone.png"
    fig.savefig(path, dpi=130)
    return [path]


@register("latch_force_fit", "beyond the paper (F(T) of a latch vs eq:latch)")
def latch_force_fit(outdir: Path, quick: bool) -> list[Path]:
    """F(T)/F0 of the default parabolic latch on the shell and its fitted releases."""
    from lamsa.core.release import get_protocol
    from lamsa.latch import make_body, make_latch, run_latch
    from lamsa.plotting.latch import plot_latch_force_fit

    res = run_latch(make_body("shell"), make_latch("parabolic"), compare=False)
    run = res.run
    from lamsa.latch import fit_release

    fit = fit_release(run.T, run.f, run.unlatch_time)
    tf = np.linspace(0, 2 * run.unlatch_time, 400)
    fits = {rf"{k}, $\tau = {fit.tau[k]:.3g}$ (RMS {fit.residual[k]:.2g})":
            (tf, get_protocol(k, fit.tau[k]).value(tf)) for k in fit.tau}
    fig, _ = plot_latch_force_fit(run.T, run.f, fits, t_end=run.unlatch_time,
                                  title="parabolic latch on the shell (defaults)")
    path = Path(outdir) / "latch_force_fit.png"
    fig.savefig(path, dpi=130)
    return [path]
