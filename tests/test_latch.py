"""The latch as a mechanism (beyond the paper; docs/latch.md): lamsa.core.latch, lamsa.latch."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lamsa.core import latch as C
from lamsa.core import release as REL
from lamsa.core.massspring import MassSpringParams
from lamsa.core.massspring import jump as ms_jump
from lamsa.core.shell.protocols import jump_protocol
from lamsa.latch import fit_release, make_latch, prescribed_jump, run_latch, to_record

# The contact ODE is solved at rtol 1e-10 (mass-spring); the independent solve below at
# rtol 1e-11: event times and velocities agree to ~1e-9, 1e-7 leaves room for the event
# location tolerances of both solvers.
RTOL_INDEPENDENT = 1e-7


# ----------------------------------------------------------------- contact geometry
@pytest.mark.parametrize("p0,mu", [(0.0, 0.1), (0.3, 0.5), (1.2, 0.4), (0.05, 2.0)])
def test_stuck_threshold_is_tan_of_friction_angle_minus_slope_angle(p0, mu):
    # force balance on the latch at rest written with angles (independent of the code's
    # slope form): motor F_m + N sin(theta) - mu N cos(theta) = 0 at the friction limit,
    # vertical load F = N cos(theta) + mu N sin(theta)
    theta = math.atan(p0)
    N = 1.0 / (math.cos(theta) + mu * math.sin(theta))
    motor = mu * N * math.cos(theta) - N * math.sin(theta)
    assert C.stuck_threshold(p0, mu) == pytest.approx(motor, rel=1e-13)  # rounding only
    assert C.stuck_threshold(p0, mu) == pytest.approx(math.tan(math.atan(mu) - theta),
                                                      rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("body", ["massspring", "shell"])
def test_stuck_boundary_matches_closed_form(body):
    """A latch resting on the curve with slope p0: stuck iff F <= (mu - p0)/(1 + mu p0)."""
    b = C.massspring_body(5.0) if body == "massspring" else C.shell_body(1.0, 0.1, 5)
    R, mu, x0 = 0.2, 0.5, 0.06  # p0 = x0/R = 0.3
    thr = (mu - 0.3) / (1 + mu * 0.3)
    for F, stuck in [(0.999 * thr, True), (1.001 * thr, False)]:
        lt = C.Latch(C.LatchGeometry("parabolic", R, start=x0), C.Motor("constant", F), 1.0, mu)
        run = C.simulate(b, lt, dt=1e-2, t_max=0.05)
        assert run.stuck is stuck
        if stuck:
            assert "tan(phi - theta0)" in run.reason and run.status == "stuck"
        else:
            assert run.V_latch[-1] > 0  # it slides out


def test_latch_slides_out_by_itself_when_slope_beats_friction():
    """p0 > mu and no motor: the spring pushes the latch out (threshold < 0), it jumps."""
    lt = C.Latch(C.LatchGeometry("parabolic", 0.2, start=0.1), C.Motor("speed", 0.0, 0.0),
                 1.0, 0.2)
    run = C.simulate(C.massspring_body(5.0), lt, dt=1e-2)
    assert not run.stuck and run.jumped


def test_coasting_latch_stops_where_friction_beats_slope():
    """A latch launched at V0 without motor, mu > p on the whole surface, stops: stuck."""
    lt = C.Latch(C.LatchGeometry("parabolic", 0.5, width=0.1), C.Motor("speed", 0.0, 0.05),
                 1.0, 0.5)
    run = C.simulate(C.massspring_body(5.0), lt, dt=1e-3)
    assert run.stuck and run.status == "stuck"
    assert "static friction holds" in run.reason
    # it stopped on the surface, where the slope is below mu
    assert C.LatchGeometry("parabolic", 0.5, width=0.1).slope(run.X[-1]) < 0.5
    assert run.V_latch[-1] == 0.0


# ----------------------------------------------------------------- limits: the step
def test_infinitely_fast_frictionless_latch_is_the_instantaneous_release():
    """V0 -> inf on a curved surface: the surface leaves at once and the coupled jump is the
    instantaneous release (SI eq:massspring_Z1).  The point mass separates at T = 0 exactly
    (f < 0 at T = 0+) and its jump is the step's to rounding."""
    body = C.massspring_body(5.0, 0.1, 0.1)
    lt = C.Latch(C.LatchGeometry("parabolic", 0.1), C.Motor("speed", 0.0, 1e3), 1.0, 0.0)
    run = C.simulate(body, lt, dt=1e-3)
    assert run.unlatch_reason == "separation" and run.unlatch_time == 0.0
    ref = prescribed_jump(body, REL.step())
    # exact modal propagation vs the exact oscillator kernel: rounding only
    assert run.T_jump == pytest.approx(ref["takeoff_time"], rel=1e-9)
    assert run.takeoff_velocity == pytest.approx(ref["takeoff_velocity"], rel=1e-9)


def test_infinitely_fast_latch_on_the_shell_is_the_fast_ramp_limit():
    """The shell's centre has no mass: its force falls through the quasi-static tail's
    compliance within ~2.6e-6 here; the jump is the tau -> 0 limit of prescribed ramps
    (SI eq:R with a linear ramp of tau = 1e-4 on 401 modes; docs/latch.md: lamsa's own
    tau = 0 step path gives T_jump = 0.0654 instead, a different, conditionally convergent
    limit)."""
    body = C.shell_body(1.0, 0.1, 7)
    lt = C.Latch(C.LatchGeometry("parabolic", 0.1), C.Motor("speed", 0.0, 1e3), 1.0, 0.0)
    run = C.simulate(body, lt, dt=1e-3)
    assert run.unlatch_reason == "separation" and run.unlatch_time < 1e-5
    ref = prescribed_jump(body, REL.linear(1e-4), 401)
    # the ramps converge like tau (T_jump 0.130028 at tau = 1e-4, 0.129941 at 1e-5 with
    # 1001 modes): 1e-3 covers tau = 1e-4 against the coupled 2.6e-6
    assert run.T_jump == pytest.approx(ref["takeoff_time"], rel=1e-3)
    assert run.takeoff_velocity == pytest.approx(ref["takeoff_velocity"], rel=1e-4)


def test_massless_fast_motor_converges_to_the_instantaneous_release():
    """Frictionless latch, M -> 0 with a motor F -> inf: the release time -> 0 and the jump
    tends to the step's; the error falls at least like the release time."""
    body = C.massspring_body(5.0, 0.1, 0.1)
    ref = prescribed_jump(body, REL.step())
    errs, tus = [], []
    for M, F in [(1.0, 10.0), (0.05, 1e3)]:  # F/M = 10, 2e4 (inside docs/limits.md)
        lt = C.Latch(C.LatchGeometry("circular", 0.1), C.Motor("constant", F), M, 0.0)
        run = C.simulate(body, lt, dt=1e-3)
        tus.append(run.unlatch_time)
        errs.append(abs(run.takeoff_velocity - ref["takeoff_velocity"]))
    assert tus[1] < 0.05 * tus[0]
    assert errs[1] < 0.1 * errs[0] and errs[1] < 1e-3


# ----------------------------------------------------------------- prescribed paths
def test_prescribed_latch_path_gives_the_closed_form_force():
    """M = inf: X = V0 T, u = y_L(V0 T) = (V0 T)^2/(2 R); the mass-spring equation then gives
    f = 1 - (u'' + Gamma u' + u)/(1 - 1/beta) in closed form until f = 0."""
    beta, G, R, V0 = 5.0, 0.1, 0.5, 0.3
    body = C.massspring_body(beta, G, 0.1)
    lt = C.Latch(C.LatchGeometry("parabolic", R, width=2.0), C.Motor("speed", 0.0, V0),
                 math.inf, 0.0)
    run = C.simulate(body, lt, dt=1e-3)
    # the first sample is the latched f = 1; the moving latch changes f at once at T = 0+
    assert run.T[0] == 0.0 and run.f[0] == 1.0
    keep = run.T[1:] <= run.unlatch_time
    T = run.T[1:][keep]
    u, du, ddu = (V0 * T) ** 2 / (2 * R), V0**2 * T / R, V0**2 / R
    f = 1.0 - (ddu + G * du + u) / (1.0 - 1.0 / beta)
    np.testing.assert_allclose(run.f[1:][keep], f, atol=1e-9)  # ODE rtol 1e-10
    # separation where the closed form reaches 0
    Ts = np.roots([0.5 * V0**2 / R, G * V0**2 / R, V0**2 / R - (1 - 1 / beta)])
    assert run.unlatch_time == pytest.approx(float(Ts[Ts > 0][0]), rel=1e-9)


@pytest.mark.parametrize("body", ["massspring", "shell"])
def test_produced_force_replayed_as_a_protocol_gives_the_same_jump(body):
    """A latch leaving along its path produces f(T); the prescribed-protocol machinery of
    lamsa (massspring.jump, shell jump_protocol) fed that f(T) as a table gives the
    coupled jump."""
    if body == "massspring":
        b = C.massspring_body(5.0, 0.1, 0.1)
        lt = make_latch("circular", latch_radius=0.3, motor_force=0.8, motor_speed=2.0)
        # the table interpolates f linearly between the 1e-3 samples: O(dt^2 f'') ~ 1e-6
        tol = 1e-5
    else:
        b = C.shell_body(1.0, 0.1, 7)
        lt = make_latch("parabolic", latch_radius=0.1)
        # plus the 201-mode series of jump_protocol vs the 7 dynamic + quasi-static tail
        # modes of the coupling (docs/latch.md: 1e-5 relative on V)
        tol = 5e-5
    run = C.simulate(b, lt, dt=1e-3)
    ts, fs = run.force_protocol_samples()
    ref = prescribed_jump(b, REL.tabulated(ts, fs), 201 if body == "shell" else "converged")
    assert run.jumped and ref["jumped"]
    assert run.T_jump == pytest.approx(ref["takeoff_time"], rel=tol)
    assert run.takeoff_velocity == pytest.approx(ref["takeoff_velocity"], rel=tol)


# ----------------------------------------------------------------- energy ledger
@pytest.mark.parametrize("geometry,motor,mu", [
    ("parabolic", C.Motor("linear", 1.0, 2.0), 0.2),
    ("circular", C.Motor("constant", 0.6), 0.3),
    ("parabolic", C.Motor("speed", 0.0, 0.5), 0.1),
])
def test_energy_ledger_closes_massspring(geometry, motor, mu):
    """motor work = latch KE gain + friction loss + body energy gain + damping loss, with
    the body's energy computed here from u, u': u'^2/2 + (u - 1)^2/2 + u/beta (units k l0^2)."""
    beta = 5.0
    b = C.massspring_body(beta, 0.1, 0.1)
    lt = C.Latch(C.LatchGeometry(geometry, 0.3, runway=0.05), motor, 0.5, mu)
    run = C.simulate(b, lt, dt=1e-3)
    assert run.jumped
    L = run.ledger
    E = 0.5 * run.velocity**2 + 0.5 * (run.rise - 1) ** 2 + run.rise / beta
    gap = L["motor_work"] - (L["latch_kinetic_energy"] - L["latch_kinetic_energy"][0]) \
        - L["friction_loss"] - (E - E[0]) - L["damping_loss"]
    contact = run.T <= (run.unlatch_time if math.isfinite(run.unlatch_time) else run.T_jump)
    # contact phase: all terms are quadratures of the rtol-1e-10 ODE
    assert np.max(np.abs(gap[contact])) < 1e-8
    # free phase: damping and the coasting latch's motor work by the trapezoidal rule on
    # the 1e-3 samples, O(dt^2) per unit time
    assert np.max(np.abs(gap)) < 1e-6
    assert L["friction_loss"][-1] > 0 if mu > 0 else True


def test_energy_ledger_closes_shell():
    b = C.shell_body(1.0, 0.1, 7)
    lt = make_latch("parabolic", latch_radius=0.1, friction=0.2)
    run = C.simulate(b, lt, dt=1e-3)
    L = run.ledger
    gap = L["motor_work"] - (L["latch_kinetic_energy"] - L["latch_kinetic_energy"][0]) \
        - L["friction_loss"] - (L["body_energy"] - L["body_energy"][0]) - L["damping_loss"]
    contact = run.T <= run.unlatch_time
    # contact ODE at rtol 1e-8 on energies of O(1)
    assert np.max(np.abs(gap[contact])) < 1e-6
    # the hand-over to 201 free modes at separation (f = 0 there) and the trapezoidal
    # damping quadrature afterwards
    assert np.max(np.abs(gap)) < 1e-5


# ----------------------------------------------------------------- independent solve
def _independent_massspring(beta, Gam, mu_m, geo, M, mu, F, Vmax, V0):
    """The coupled point mass + latch written in dimensional SI units and solved with
    solve_ivp on the full state (z, z', x, x'): at each instant the accelerations and the
    contact multiplier come from a 3x3 linear system (Lagrange multiplier of z = y_L(x),
    Coulomb friction mu lambda along the contact).  Returns dimensionless (t_unlatch,
    t_jump, v_jump)."""
    m1, k, l0 = 2e-3, 50.0, 0.02
    g = k * l0 / (m1 * beta)
    gam = Gam * math.sqrt(k * m1)
    mL = M * m1
    f0 = k * l0 - m1 * g
    w = math.sqrt(k / m1)
    Fm, vmax, v0 = F * f0, Vmax * l0 * w, V0 * l0 * w
    Rr, D, W = geo.radius * l0, geo.runway * l0, geo.width * l0
    x_end = D + W

    def shape(x):
        xi = max(x - D, 0.0)
        if geo.kind == "parabolic":
            return xi * xi / (2 * Rr), xi / Rr, (1 / Rr if x >= D else 0.0)
        xi = min(xi, Rr * (1 - 1e-12))
        s = math.sqrt(Rr * Rr - xi * xi)
        return Rr - s, xi / s, (Rr * Rr / s**3 if x >= D else 0.0)

    def motor(v):
        if V0 > 0:
            return 0.0
        return Fm * max(0.0, 1 - v / vmax) if math.isfinite(vmax) else Fm

    def accel(y):
        z, vz, x, vx = y
        _, p, kap = shape(x)
        A = np.array([[m1, 0.0, 1 + mu * p], [0.0, mL, -(p - mu)], [1.0, -p, 0.0]])
        rhs = np.array([-gam * vz - k * (z - l0) - m1 * g, motor(vx), kap * vx * vx])
        return np.linalg.solve(A, rhs)

    def f_contact(t, y):
        az, ax, lam = accel(y)
        return np.array([y[1], az, y[3], ax])

    def lam_ev(t, y):
        return accel(y)[2]
    lam_ev.terminal, lam_ev.direction = True, -1

    def edge_ev(t, y):
        return x_end - y[2]
    edge_ev.terminal = True

    target = l0 + mu_m * m1 * g / k

    def lift_ev(t, y):
        return y[0] - target
    lift_ev.terminal, lift_ev.direction = True, 1

    y0 = [0.0, 0.0, 0.0, v0]
    s1 = solve_ivp(f_contact, (0, 50 / w), y0, method="DOP853", rtol=1e-11, atol=1e-15,
                   events=[lam_ev, edge_ev, lift_ev])
    if s1.t_events[2].size:
        return math.nan, s1.t_events[2][0] * w, s1.y_events[2][0][1] / (l0 * w)
    t_u = s1.t[-1]
    ys = s1.y[:, -1]

    def f_free(t, y):
        return [y[1], (-gam * y[1] - k * (y[0] - l0) - m1 * g) / m1]

    s2 = solve_ivp(f_free, (t_u, 50 / w), ys[:2], method="DOP853", rtol=1e-11, atol=1e-15,
                   events=[lambda t, y: y[0] - target])
    return t_u * w, s2.t_events[0][0] * w, s2.y_events[0][0][1] / (l0 * w)


@pytest.mark.parametrize("kind,R,D,M,mu,F,Vmax,V0", [
    ("parabolic", 0.3, 0.0, 1.0, 0.0, 1.0, math.inf, 0.0),
    ("parabolic", 0.2, 0.05, 0.3, 0.2, 0.7, 1.5, 0.0),
    ("circular", 0.3, 0.0, 2.0, 0.1, 1.5, 3.0, 0.0),
    ("circular", 0.4, 0.1, 5.0, 0.05, 0.0, 0.0, 0.4),
])
def test_massspring_coupling_matches_independent_solve_ivp(kind, R, D, M, mu, F, Vmax, V0):
    beta, Gam, mu_m = 5.0, 0.1, 0.1
    geo = C.LatchGeometry(kind, R, D)
    if V0 > 0:
        mot = C.Motor("speed", 0.0, V0)
    else:
        mot = C.Motor("linear", F, Vmax)
    run = C.simulate(C.massspring_body(beta, Gam, mu_m), C.Latch(geo, mot, M, mu), dt=1e-3)
    t_u, t_j, v_j = _independent_massspring(beta, Gam, mu_m, geo, M, mu, F, Vmax, V0)
    assert run.jumped
    assert run.unlatch_time == pytest.approx(t_u, rel=RTOL_INDEPENDENT)
    assert run.T_jump == pytest.approx(t_j, rel=RTOL_INDEPENDENT)
    assert run.takeoff_velocity == pytest.approx(v_j, rel=RTOL_INDEPENDENT)


# ----------------------------------------------------------------- shell: modes
@pytest.mark.slow
def test_shell_coupling_converges_in_the_dynamic_modes():
    """The quasi-static tail above N dynamic modes: T_jump and V settle as N grows."""
    lt = make_latch("circular", latch_radius=0.1)
    out = [C.simulate(C.shell_body(1.0, 0.1, n), lt, dt=1e-2) for n in (3, 7)]
    ref = C.simulate(C.shell_body(1.0, 0.1, 9), lt, dt=1e-2)
    e = [abs(r.takeoff_velocity - ref.takeoff_velocity) for r in out]
    # measured (docs/latch.md): V(3) - V(9) = 2.7e-5 relative, V(7) - V(9) = 1.2e-6
    assert e[1] < e[0] and e[1] < 1e-5 * ref.takeoff_velocity


def test_shell_tail_compliance_is_the_rest_of_one_over_48():
    for n in (1, 7, 15):
        b = C.shell_body(1.0, 0.1, n)
        assert b.tail_compliance + math.fsum(b.w) == pytest.approx(1 / 48, rel=1e-14)


# ----------------------------------------------------------------- fit, record, errors
def test_fit_release_recovers_each_protocol():
    # the fit resamples the data linearly: with 20001 samples on [0, 2] the interpolation
    # error h^2 f''/8 is ~1e-7 for exp(-T/0.05); the search itself converges to 1e-10
    T = np.linspace(0, 2.0, 20001)
    for name, tau in [("exponential", 0.05), ("linear", 0.3), ("cosine", 0.3)]:
        f = REL.get_protocol(name, tau).value(T)
        fit = fit_release(T, f, 1.0)  # window [0, 2]: the exponential is ~e^-40 at its end
        assert fit.best == name
        assert fit.best_tau == pytest.approx(tau, rel=1e-5)
        assert fit.best_residual < 1e-6


def test_run_latch_record_has_the_issue_keys():
    b = C.massspring_body(5.0)
    rec = to_record(run_latch(b, make_latch("parabolic")))
    for key in ("takeoff_time", "takeoff_velocity", "peak_power", "peak_kinetic_energy",
                "peak_acceleration", "unlatch_time", "stuck"):
        assert key in rec
    assert rec["stuck"] is False and rec["effective_release"]["best"] in REL.PROTOCOL_NAMES
    stuck = to_record(run_latch(b, make_latch("parabolic", friction=0.5, motor_force=0.3)))
    assert stuck["stuck"] is True and "tan(phi - theta0)" in stuck["reason"]


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="latch radius"):
        C.LatchGeometry("parabolic", -1.0)
    with pytest.raises(ValueError, match="geometry"):
        C.LatchGeometry("square", 1.0)
    with pytest.raises(ValueError, match="latch mass"):
        C.Latch(mass=0.0)
    with pytest.raises(ValueError, match="friction"):
        C.Latch(friction=-0.1)
    with pytest.raises(ValueError, match="exceeds the limit"):
        C.simulate(C.massspring_body(5.0), C.Latch(), dt=1e-5, t_max=100)
    with pytest.raises(ValueError, match="latch mass"):
        C.Latch(mass=1e-3)
    with pytest.raises(ValueError, match="beta"):
        C.massspring_body(0.5)


def test_prescribed_jump_helpers_match_the_library():
    b = C.massspring_body(5.0, 0.1, 0.1)
    p = REL.exponential(0.2)
    r = ms_jump(MassSpringParams(5.0, 0.1, 0.1), p)
    assert prescribed_jump(b, p)["takeoff_time"] == r.T_jump
    s = C.shell_body(1.0, 0.1, 7)
    # prescribed_jump caps the shell's series at 2001 modes (truncation bound ~1e-6 of R)
    assert prescribed_jump(s, p)["takeoff_time"] == pytest.approx(
        jump_protocol(1.0, 0.2, 0.1, p).t_jump, rel=1e-6)


def test_docs_table_row_is_reproduced():
    """docs/latch.md section 6 (where the shell and the LaMSA formalism disagree): the shell
    row R = 0.1 is recomputed and its printed numbers (1 or 3 decimals) must appear."""
    from pathlib import Path

    from lamsa.latch import make_body

    rec = to_record(run_latch(make_body("shell"), make_latch("parabolic", latch_radius=0.1),
                              dt=1e-2))
    e, c = rec["effective_release"], rec["prescribed_comparison"]
    row = (f"| shell | 0.1 | {rec['unlatch_time']:.3f} | {e['best']} {e['tau']:.3f} "
           f"({e['residual']:.3f}) | {e['fits']['exponential']['tau']:.3f} "
           f"({e['fits']['exponential']['residual']:.3f}) | {rec['efficiency_percent']:.1f} | "
           f"{c['best_fit']['efficiency']:.1f} | {c['exponential_fit']['efficiency']:.1f} | "
           f"{c['replayed_force']['efficiency']:.1f} |")
    doc = (Path(__file__).parents[1] / "docs" / "latch.md").read_text()
    assert row in doc


def test_device_latch_mechanism_groups():
    """lamsa.Device [latch] mechanism -> the groups of docs/latch.md, by hand here."""
    from pathlib import Path

    from lamsa.core.shell.statics import latch_force
    from lamsa.device import Device

    path = Path(__file__).parents[1] / "examples" / "pet_strip.toml"
    d = Device.from_toml(path, mechanism="circular", latch_mass="0.1 g", friction=0.2,
                         motor_force="50 mN", motor_speed="1 m/s", latch_radius="1 mm")
    lt = d.latch_mechanism()
    sc = d.scales()
    beta = d.groups()["beta"]
    hold = abs(latch_force(beta)) * sc["force"].to("N").magnitude
    # unit conversions by pint: rounding only
    assert lt.mass == pytest.approx(1e-4 / sc["mass"].to("kg").magnitude, rel=1e-12)
    assert lt.motor.force == pytest.approx(0.05 / hold, rel=1e-12)
    assert lt.motor.speed == pytest.approx(1.0 / sc["velocity"].to("m/s").magnitude, rel=1e-12)
    assert lt.geometry.radius == pytest.approx(1e-3 / sc["height"].to("m").magnitude, rel=1e-12)
    assert lt.friction == 0.2 and lt.geometry.kind == "circular"
    d2 = Device.from_toml(path, mechanism="parabolic", latch_radius="1 mm",
                          latch_width="0.5 mm", contact_start="0.1 mm", latch_speed="0.2 m/s")
    lt2 = d2.latch_mechanism()
    h = d2.scales()["height"].to("m").magnitude
    assert lt2.geometry.width == pytest.approx(5e-4 / h, rel=1e-12)  # rounding only
    assert lt2.geometry.start == pytest.approx(1e-4 / h, rel=1e-12)
    assert lt2.motor.kind == "speed"


def test_replay_of_a_force_that_drops_at_the_edge_is_answered_not_searched(capsys):
    """Fuzz finding (issue 17): with friction 1 the produced force still carries ~0.3 F0 when
    the latch leaves its edge, so the replayed table drops to 0 within 1e-12; its variation
    J ~ 6e10 makes the truncation bound of R at 201 modes ~1e5 |F0| and the Lipschitz step
    ~1e-11: the lift-off search ran for many minutes to certify nothing.  It is now refused
    up front (jump_protocol's max_tail_rel) and reported as undetermined, with the reason."""
    import json

    from lamsa.cli import main

    assert main(["latch", "--friction", "1", "--contact-start", "0.01", "--modes", "1",
                 "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    rep = rec["prescribed_comparison"]["replayed_force"]
    assert rep["status"] == "undetermined" and "truncation bound" in rep["message"]
    assert rep["jumped"] is False and rep["takeoff_time"] is None
    # the fitted releases are smooth: searched and certified as before
    assert rec["prescribed_comparison"]["best_fit"]["status"] == "certified"


def test_max_tail_rel_refuses_only_what_it_cannot_resolve():
    # a table whose force drops within 1e-12: J ~ 2e12, nothing searched (0 evaluations)
    ts = np.array([0.0, 0.2, 0.2 + 1e-12])
    fs = np.array([1.0, 0.5, 0.0])
    r = jump_protocol(1.0, 0.2, 0.1, REL.tabulated(ts, fs), -1, 201, max_tail_rel=1e-2)
    assert r.status == 2 and r.n_evaluations == 0 and not r.jumped
    assert r.truncation_bound > 1e-2 * abs(r.latch_force)
    # the same ramp spread over 1e-2 (J = 100) is searched, and equals the unbounded call
    ts2 = np.array([0.0, 0.2, 0.21])
    a = jump_protocol(1.0, 0.2, 0.1, REL.tabulated(ts2, fs), -1, 201, max_tail_rel=1e-2)
    b = jump_protocol(1.0, 0.2, 0.1, REL.tabulated(ts2, fs), -1, 201)
    assert a.jumped and a.t_jump == b.t_jump and a.n_evaluations == b.n_evaluations > 0
