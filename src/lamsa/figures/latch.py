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

#: motor stall forces (in holding forces F0) and latch radii of the zone map; the forces
#: reach below the stuck boundary F_m/F_0 = mu = 0.1 of a latch resting on its apex
ZONE_FORCES = (0.05, 10.0)
ZONE_RADII = (0.01, 1.0)
#: grid sizes (forces x radii) per body: (quick, full).  Cost on one quiet core: a
#: point-mass run ~0.05 s, a shell run ~0.3-2 s (the contact ODE and the hand-over of the
#: quasi-static modes), stuck runs ~0: quick ~1 min (57 s CPU measured), full ~7 min
ZONE_SIZES = {"massspring": (12, 32), "shell": (6, 16)}
ZONE_FRICTION = 0.1
ZONE_NOTE = (r"Parabolic latch, latch mass $M = m_L/m_{body} = 1$, friction $\mu = 0.1$, "
             r"linear force-velocity motor of stall force $F_m$" "\n" r"and unloaded speed "
             r"$V_{max} = v_{max}/v_s = 1$; $F_0$ the latch's holding force; $R$ the "
             r"surface's apex radius in the body's height unit $L$ ($l_0$ point mass, "
             r"$l^2\kappa_0$ shell)." "\n"
             r"Velocity unit $v_s = l_0 (k/m_1)^{1/2}$ (point mass), $l^2 \kappa_0/t_0$ "
             r"(shell, centre of mass). Groups: docs/latch.md section 4.")


_ZONE_TITLES = (("massspring", r"point mass on a spring ($\beta = 5$, "
                               r"$\Gamma = 0.1$, $m_2/m_1 = 0.1$)"),
                ("shell", r"linear shell ($\beta = 1$, $H = 0.1$)"))
#: rows of motor forces per job of ``lamsa reproduce`` (lamsa.figures.runner): a shell
#: row of 16 runs is ~0.3-1.2 s of CPU, a point-mass block of 8 x 32 runs ~3 s
_ZONE_ROWS_PER_JOB = {"massspring": 8, "shell": 1}
#: CPU seconds per run (rough, a quiet core), for the runner's longest-first order
_ZONE_COST = {"massspring": 0.0125, "shell": 0.05}


def zone_rows(body: str, motor_forces, latch_radii, friction: float, dt: float):
    """The zone map of ``body`` (make_body's defaults) on these motor forces (a block of
    rows of the figure's grid) x latch radii: :func:`lamsa.latch.zone_map`."""
    from lamsa.latch import make_body, zone_map

    return zone_map(make_body(body), motor_forces, latch_radii, friction=friction, dt=dt)


def _zone_calls(n, dt, quick):
    """{title: [(args of zone_rows), ...]}: each body's grid as blocks of rows."""
    calls = {}
    for body, title in _ZONE_TITLES:
        k = n if n is not None else ZONE_SIZES[body][0 if quick else 1]
        F = np.geomspace(*ZONE_FORCES, k)
        R = np.geomspace(*ZONE_RADII, k)
        step = _ZONE_ROWS_PER_JOB[body]
        calls[title] = [(body, F[i:i + step], R, ZONE_FRICTION, dt)
                        for i in range(0, k, step)]
    return calls


def zone_data(n: int | None = None, dt: float = 1e-2, *, quick: bool = True):
    """{title: Dataset} of the zone maps on log grids (both bodies, defaults of
    docs/latch.md: parabolic latch, M = 1, mu = 0.1, V_max = 1).  ``n``: one n x n grid for
    both (tests); otherwise ZONE_SIZES.  Each map is made as blocks of rows
    (:func:`zone_rows`, shared: the jobs of ``lamsa reproduce``) joined along the motor
    force: the runs are independent, so the map equals one :func:`lamsa.latch.zone_map`
    call over the whole grid (tests/test_reproduce_runner.py)."""
    import xarray as xr

    from . import shared

    return {title: xr.concat([shared(zone_rows, *a) for a in calls], dim="motor_force",
                             data_vars="all", coords="minimal", compat="identical",
                             combine_attrs="identical")
            for title, calls in _zone_calls(n, dt, quick).items()}


def _zone_jobs(quick: bool):
    from . import Job

    return [Job(zone_rows, a, cost=_ZONE_COST[a[0]] * a[1].size * a[2].size)
            for calls in _zone_calls(None, 1e-2, quick).values() for a in calls]


@register("latch_zone", "beyond the paper (LaMSA template 'zone' plot)", jobs=_zone_jobs,
          cost=3.0)
def latch_zone(outdir: Path, quick: bool) -> list[Path]:
    """Take-off velocity over motor force x latch radius, point mass and shell."""
    from lamsa.core.latch import stuck_threshold
    from lamsa.plotting.latch import plot_latch_zone

    maps = zone_data(quick=quick)
    fig, _ = plot_latch_zone(maps, stuck_force=stuck_threshold(0.0, ZONE_FRICTION),
                             note=ZONE_NOTE)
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
    names = {"exponential": "exponential (the paper's release law)"}
    fits = {rf"{names.get(k, k)}, $\tau$ = {fit.tau[k]:.3g} (RMS {fit.residual[k]:.2g})":
            (tf, get_protocol(k, fit.tau[k]).value(tf)) for k in fit.tau}
    fig, _ = plot_latch_force_fit(
        run.T, run.f, fits, t_end=run.unlatch_time,
        title=r"parabolic latch ($R = 0.1$, $M = 1$, $\mu = 0.1$, $F_m/F_0 = 1$, "
              r"$V_{max} = 1$)" "\n" r"on the linear shell ($\beta = 1$, $H = 0.1$)")
    path = Path(outdir) / "latch_force_fit.png"
    fig.savefig(path, dpi=130)
    return [path]
