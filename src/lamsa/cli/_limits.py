"""Limits on every size a user can ask for at the command line (docs/limits.md, "Sizes").

Beyond the paper.  Each constant carries its reason; :mod:`lamsa.cli._common` checks
them while the command line is parsed, before anything is allocated.  The ranges of the
dimensionless groups come from :mod:`lamsa.core.limits` (one source for the library and
the CLI) and are re-exported here with the CLI-only ranges (non-linear rod, tracks).

Pure Python: imported before any heavy library.
"""

from __future__ import annotations

import math

from lamsa.core.limits import (  # noqa: F401 - re-exported for the command modules
    BETA_MAX,
    BETA_MIN,
    BOUNDARY_TOL_MAX,
    BOUNDARY_TOL_MIN,
    ELASTICA_BETA_MIN,
    ELASTICA_K_MAX,
    ELASTICA_K_MIN,
    H_MAX,
    MS_BETA_MAX,
    MS_BETA_MIN,
    MS_GAMMA_MAX,
    MS_MU_MAX,
    MS_TAU_MAX,
    MS_TAU_MIN,
    ROD_TAU_MAX,
    ROD_TAU_MIN,
    RTOL_MAX,
    RTOL_MIN,
    TAU_MAX,
    TAU_MIN,
    TAU_RTOL_MAX,
    TAU_RTOL_MIN,
)

# ------------------------------------------------------------------------------ grids
#: points on one axis given as A:B:N or a list: an axis of 1e5 points is already far finer
#: than any figure; the whole grid is further limited by its memory estimate (check_memory)
AXIS_POINTS_MAX = 100_000
#: damping values of one phase sweep / efficiency run: each H is a separate sweep of the
#: (beta, tau) plane, 1000 of them already take hours
DAMPING_VALUES_MAX = 1_000
#: bytes of memory per grid point of a phase sweep: 8 float64 / bool result variables held
#: twice (the dataset and the chunk being assembled) plus the netCDF encoding buffer
PHASE_BYTES_PER_POINT = 160
#: modelled CPU seconds of a linear `lamsa phase` grid (one column solve per (tau, H), all betas
#: at once; lamsa.core.shell.efficiency_cost.column_cost): 4 h, as the non-linear map's.  A
#: 512 x 512 slice is ~5 s modelled; tau = 0 costs ~35 s a beta (the filtered series) and an
#: over-damped H ~0.05 s a point, which the points and memory limits alone did not bound
PHASE_COST_MAX_S = 14_400.0
#: efficiency curves (beta values x H values) in one call: each is a refined curve of up to
#: --max-evaluations solves
EFFICIENCY_CURVES_MAX = 1_000
#: efficiency curves that may contain tau = 0: each tau = 0 point is the filtered
#: instantaneous-release solve, ~20-35 s on a 2-core machine (the fuzz found 12 such curves
#: running for minutes)
EFFICIENCY_TAU0_CURVES_MAX = 1
#: modelled CPU seconds of one `lamsa efficiency` run (lamsa.core.shell.efficiency_cost, an
#: over-estimate on one core of the 2-core reference machine): a larger initial grid is
#: refused before any work and the refinement stops at it, so every accepted run ends in
#: bounded time (the issue-17 run of 1e-6,30 x 0.1,1e4 x 1e-5..0.5 took > 200 s before)
EFFICIENCY_COST_MAX_S = 60.0
#: modelled CPU seconds of a `boundary` run (lamsa.core.shell.efficiency_cost.boundary_cost:
#: the scan's columns and the bisection of two edges per beta): a scan is 120 columns per
#: beta set by default, so the default is longer than efficiency's; it refuses the explicit
#: many-mode, over-damped scans that ran for minutes unbounded (fuzz finding: `--modes
#: 100000 --damping 31.3 --beta 31.3` > 120 s; --modes 400000 there: 1 420 s modelled)
BOUNDARY_COST_MAX_S = 600.0
#: the most `--max-cost` may ask for: a day
EFFICIENCY_COST_CEILING_S = 86_400.0
#: modelled CPU seconds of a `design` run (lamsa.designer.design_cost: evaluations x one
#: evaluation at the dearest corner of the bounds; the rod's from lamsa.core.rod_cost), an
#: hour: the default linear run (PET strip, 462 evaluations) is modelled at 47 s; a rod run
#: for the jump height (the flight to its cap) at ~10 s an evaluation (N = 32), so the
#: default rod run (462 evaluations, 4 800 s modelled) is refused, `--maxiter 2` (95 s
#: measured, no bound before: fuzz finding) is 1 830 s and runs
DESIGN_COST_MAX_S = 3_600.0
#: the most `design --max-cost` may ask for: a week (a rod design of 500 generations)
DESIGN_COST_CEILING_S = 604_800.0
#: modelled CPU seconds of a `predict` run on the rod (lamsa.uncertainty.predict_cost: the
#: resolution ladder N = 32, 64, 128, 256 of resolved_jump, each with its error estimate
#: and flight, plus the Monte Carlo samples at N <= 64; every contact to t_max and every
#: flight to its cap): two hours.  The ladder alone is modelled at >= 410 s at any tau (its
#: N = 256 run ~260 s), so `nonlinear`'s 300 s would refuse every rod prediction; 7 200 s
#: admits the ladder up to tau ~ 7 and the default rod Monte Carlo (200 samples at N = 64,
#: ~21 s each modelled) up to tau ~ 1; the fuzz finding (tau = 15.9: 9 480 s modelled,
#: > 120 s measured unchecked) is refused.  The linear model is not costed (milliseconds)
PREDICT_COST_MAX_S = 7_200.0
#: the most `predict --max-cost` may ask for: a week
PREDICT_COST_CEILING_S = 604_800.0
#: jump() solves per efficiency curve: 1e6 solves at ~1 ms is a quarter of an hour per curve
EVALUATIONS_MAX = 1_000_000
#: log-spaced tau scan points of `boundary`: one column solve each, for every beta
N_SCAN_MAX = 100_000

# ------------------------------------------------------------------------------ modes
#: modes of an explicit `--modes N`: the 'converged' policy needs ~ (2 pi^3 tau rtol)^(-1/2)
#: modes, 1.3e5 at tau = 1e-6 and rtol = 1e-6; 1e6 modes are 8 MB per modal array and
#: O(1e6) work per evaluation of R (the request of 1e8 modes asked for 191 GiB)
MODES_MAX = 1_000_000

# --------------------------------------------------------------------- non-linear rod
#: rod segments N (even): the explicit time step is 0.2/N^2, so the cost of one jump grows
#: as N^3 (64 segments: ~3 s, 128: ~25 s, 256: ~3 min on one core); memory O(N^2) for the
#: contact system (1e5 segments asked for 74.5 GiB)
SEGMENTS_MIN = 4
SEGMENTS_MAX = 256
#: points of a non-linear map (`lamsa phase --model nonlinear`): each is a rod jump to
#: lift-off, ~10-60 ms at N = 64 (2 cores: 64 x 64 in ~1 min, docs/nonlinear.md), growing as
#: N^3; 128 x 128 is ~4-5 min at N = 64 and hours at N = 256
NONLINEAR_MAP_POINTS_MAX = 16_384
#: bytes per point of a non-linear map: 11 result variables (float64/int64/bool) held twice
#: (dataset and row) plus the netCDF encoding buffer
NONLINEAR_MAP_BYTES_PER_POINT = 200
#: curvature K = l |kappa0|: the arch closes into a full circle at K = 2 pi
ROD_K_MAX = 2 * math.pi
# the rod's release time: ROD_TAU_MIN, ROD_TAU_MAX of lamsa.core.limits (one range), its cost
# bounded by --max-cost (ROD_RUN_COST_MAX_S, NONLINEAR_MAP_COST_MAX_S below)
#: modelled CPU seconds of one rod run (`lamsa nonlinear`, lamsa.core.rod_cost.run_cost, a
#: worst case: the contact phase to t_max = 5 + 20 tau and the flight to its 1e6-step cap,
#: with the N/2, N/4, N/8 runs of the error estimate): larger runs are refused before any
#: work.  300 s admits the default N = 64 for tau in [1.6e-5, 30] (126 s at tau = 10), N = 128 up to
#: tau ~ 3 and N = 256 at small tau; N = 256, tau = 10 is 5 200 s (it took hours unchecked)
ROD_RUN_COST_MAX_S = 300.0
#: modelled CPU seconds of a non-linear map (lamsa.core.rod_cost.map_cost, the same worst
#: case without the flight): 14 400 s (4 h) admits the documented 64 x 64 map at N = 64
#: (tau 0.005..0.5 log: 12 650 s modelled, ~3 min measured: its points lift off after
#: 1/20 - 1/80 of t_max); the largest map, 16 384 points at N = 256, tau = 10, is ~1e8 s
NONLINEAR_MAP_COST_MAX_S = 14_400.0
#: the most `--max-cost` may ask for: a day for one rod run, a week for a map
ROD_RUN_COST_CEILING_S = 86_400.0
NONLINEAR_MAP_COST_CEILING_S = 604_800.0
#: animation frames: each is one rendered image (~0.1 s); 1000 frames is 40 s at 24 fps
FRAMES_MAX = 1_000
#: frames per second: GIF timing has a resolution of 10 ms, so 100 fps is its maximum
FPS_MAX = 100

# ---------------------------------------------------------------- tracks (simulated/read)
#: samples of a simulated record (fps x duration): one CSV row each (~120 bytes), 1e6 rows
#: ~ 120 MB; `simulate-tracks --fps 1e9` asked for more memory than the machine had
TRACK_SAMPLES_MAX = 1_000_000
#: frame rate of a simulated record [1/s]: high-speed cameras reach ~1e5 frames/s
TRACK_FPS_MAX = 1e6
#: record length [s]: the strip's oscillation decays within a fraction of a second
TRACK_DURATION_MAX = 1e3
#: input files (tracks CSV): 256 MiB is ~2e6 rows, far beyond a tracked video
INPUT_BYTES_MAX = 256 * 2**20
#: physical parameters of the simulated strip (SI units): wide enough for every real strip,
#: narrow enough that t_s, the coordinates and their squares stay finite in float64
LENGTH_RANGE = (1e-6, 1e3)  # [m]
THICKNESS_RANGE = (1e-9, 1.0)  # [m]
DENSITY_RANGE = (1e-3, 1e5)  # [kg/m^3]
MODULUS_RANGE = (1e-3, 1e13)  # [Pa]
TIME_SCALE_RANGE = (1e-9, 1e6)  # [s]
KAPPA0_MAX = 1e9  # |kappa0| [1/m]
NOISE_MAX = 1.0  # [m]: noise beyond a metre hides any strip
VELOCITY_MAX = 1e4  # |v| [m/s]
SPIN_MAX = 1e6  # |spin| [rad/s]
GRAVITY_MAX = 1e3  # [m/s^2]
AMPLITUDE_MAX = 1e3  # |amplitude|, |mode3| [-] (fractions of the equilibrium altitude)
PHASE_MAX = 1e6  # |phase| [rad]
SEED_MAX = 2**32 - 1

# ----------------------------------------------------------------------------- cases
#: larva modulus E [Pa]: soft tissue is 1e2..1e7 Pa; the window keeps t_s finite
LARVA_MODULUS_RANGE = (1e-3, 1e12)

# ------------------------------------------------------------------ curvature (non-linear)
#: K = l |kappa0| of the rod: below 1e-6 the arch is flat to round-off (the linear theory is
#: exact there: use `lamsa jump`); the arch closes into a circle at 2 pi (ROD_K_MAX).  The
#: elastica's K and beta ranges are the core's (ELASTICA_K_MIN, ELASTICA_K_MAX,
#: ELASTICA_BETA_MIN, imported above: one source for the library and `lamsa elastica`)
K_MIN = 1e-6
