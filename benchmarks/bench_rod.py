"""Benchmark: the non-linear rod against PyElastica on the same physics (issue 20).

What is compared, exactly (docs/nonlinear.md "Speed and the PyElastica comparison"):

1. **Same physics, both codes**: the *free* rod (no floor, no latch, no drag) with gravity,
   released at rest from the discrete latched shape of K = 3, beta = 10 (our
   ``latched_state``, N = 64), integrated for the simulated time T = T_jump of the full
   jump at tau = 0.05.  Both have 64 segments, the same length, mass per length, bending
   stiffness E I = 1, natural curvature and gravity K/beta.  The rest curvature sign is
   checked, not assumed: the arch height a(t) = z_centre - (z_0 + z_N)/2 of both codes is
   compared at T/4, T/2, 3T/4, T, and PyElastica is also run with the opposite sign (which
   must disagree).  Each code runs at the step its own scheme needs: ours RATTLE at
   dt = 0.2/N^2 (the stability limit of the bending waves is 0.5/N^2); PyElastica's
   extensible Cosserat rod (r = l/100: stretch strain ~1e-4) position Verlet at
   dt = 0.5 dl/c (c the bar wave speed: its stretch waves limit the step), and at half
   that step to show its answer is converged in dt.
2. **Our full jump** (latched-state solve, release, contact, lift-off; what `lamsa
   nonlinear --no-flight` computes) against PyElastica's free rod over the same simulated
   time: a lower bound of the ratio for the full jump, since PyElastica would still need
   the latched-state solve, the unilateral contact and the latch (Python-level forcing).

Not benchmarked: the full jump (latched state, release, contact, lift-off) in PyElastica too:
it has no latched-state solver, no monitored unilateral contact and no lift-off event, so
that would time Python-level custom forcing and a penalty floor written here, a different
contact model (docs/nonlinear.md "Speed and the PyElastica comparison").

PyElastica is optional (``pip install pyelastica``; not a lamsa dependency): without it only
our times are printed.  Prints every time, the agreement of a(t), and the ratios.
"""

from __future__ import annotations

import math
import time

import numpy as np

from lamsa.core import rod as _rod
from lamsa.core import rod_kernels as _k
from lamsa.core.rod import latched_state, nonlinear_jump

K, BETA, TAU, N = 3.0, 10.0, 0.05, 64
RADIUS = 0.01  # PyElastica's rod radius [l]: stretch strain ~ (r/l)^2 K ~ 1e-4


def arch_height(x, z):
    del x
    n = len(z) - 1
    return z[n // 2] - 0.5 * (z[0] + z[n])


def ours_free(st, T, repeat=3):
    """Our free rod from the latched shape: the flight integrator of nonlinear_jump."""
    n = st.n_segments
    prof, m, kap, B, Hn = _rod._profile_arrays(n, K, 0.0)
    dt = _rod.default_time_step(n, 0.0)
    steps = int(math.ceil(T / dt))
    dt = T / steps
    every = steps // 4
    best, out = np.inf, None
    for _ in range(repeat):
        x, z = st.x.copy(), st.z.copy()
        vx, vz = np.zeros(n + 1), np.zeros(n + 1)
        t0 = time.perf_counter()
        res = _k.integrate(x, z, vx, vz, m, 1.0 / n, kap, B, K / BETA, Hn, dt,
                           np.zeros(steps + 1), 0.0, n // 2, False, steps, 2, np.nan, np.nan,
                           _rod._NEWTON_TOL, every, True)
        best = min(best, time.perf_counter() - t0)
        out = res[3]
    a = [arch_height(*out[i]) for i in (1, 2, 3, 4)]
    return best, steps, a


def ours_full(repeat=3):
    nonlinear_jump(K, BETA, TAU, 0.0, n_segments=N, flight=False)  # compile / cache load
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = nonlinear_jump(K, BETA, TAU, 0.0, n_segments=N, flight=False)
        best = min(best, time.perf_counter() - t0)
    return r, best


def pyelastica_free(st, T, sign=1.0, dt_factor=1.0):
    """PyElastica's Cosserat rod set to the same state: positions and directors of our
    latched shape, rest curvature ``-sign K`` about d2 (d1 = z, d2 = -y, d3 = x for the
    straight rod, so the arch that bulges up, theta' = -K, has kappa_2 = -K)."""
    import elastica as ea

    class Sim(ea.BaseSystemCollection, ea.Forcing):
        pass

    n = st.n_segments
    area = math.pi * RADIUS**2
    inertia = math.pi * RADIUS**4 / 4
    density = 1.0 / area  # mass per length 1, as ours
    E = 1.0 / inertia  # E I = 1, so the time unit is ours
    rod = ea.CosseratRod.straight_rod(n, np.zeros(3), np.array([1.0, 0.0, 0.0]),
                                      np.array([0.0, 0.0, 1.0]), 1.0, RADIUS, density,
                                      youngs_modulus=E, shear_modulus=E / 1.5)
    th = np.arctan2(np.diff(st.z), np.diff(st.x))
    rod.position_collection[0, :] = st.x
    rod.position_collection[1, :] = 0.0
    rod.position_collection[2, :] = st.z
    d = rod.director_collection
    d[0, 0, :], d[0, 1, :], d[0, 2, :] = -np.sin(th), 0.0, np.cos(th)  # d1: normal
    d[1, 0, :], d[1, 1, :], d[1, 2, :] = 0.0, -1.0, 0.0  # d2 = d3 x d1
    d[2, 0, :], d[2, 1, :], d[2, 2, :] = np.cos(th), 0.0, np.sin(th)  # d3: tangent
    rod.rest_kappa[1, :] = -sign * K
    sim = Sim()
    sim.append(rod)
    sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.array([0.0, 0.0, -K / BETA]))
    sim.finalize()
    c = math.sqrt(E / density)
    dt = dt_factor * 0.5 * (1.0 / n) / c
    steps = 4 * int(math.ceil(T / dt / 4))
    stepper = ea.PositionVerlet()
    a = []
    import contextlib
    import io

    t0 = time.perf_counter()
    t = 0.0
    with contextlib.redirect_stdout(io.StringIO()):  # its "Final time of simulation" lines
        for _ in range(4):  # integrate() runs for a duration, from restart_time
            t = ea.integrate(stepper, sim, T / 4, steps // 4, restart_time=t,
                             progress_bar=False)
            a.append(arch_height(rod.position_collection[0], rod.position_collection[2]))
    return time.perf_counter() - t0, steps, a


def main() -> int:
    import os

    print(f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores; K = {K:g}, "
          f"beta = {BETA:g}, N = {N}")
    r, t_full = ours_full()
    T = r.t_jump
    st = latched_state(K, BETA, N)
    t_free, s_free, a_ours = ours_free(st, T)
    print(f"lamsa full jump (latched state, release at tau = {TAU:g}, contact, lift-off): "
          f"T_jump = {T:.5f}, {t_full * 1e3:.1f} ms")
    print(f"lamsa free rod from the latched shape to T: {s_free} RATTLE steps, "
          f"{t_free * 1e3:.1f} ms; a(T/4..T) = {', '.join(f'{v:.5f}' for v in a_ours)}")
    try:
        import elastica  # noqa: F401
    except ImportError:
        print("pyelastica unavailable (pip install pyelastica): no comparison")
        return 0
    try:
        pyelastica_free(st, 0.01)  # warm up its numba kernels
        t_pe, s_pe, a_pe = pyelastica_free(st, T)
        _, s_pe2, a_pe2 = pyelastica_free(st, T, dt_factor=0.5)
        _, _, a_wrong = pyelastica_free(st, T, sign=-1.0)
    except Exception as exc:  # an incompatible PyElastica API
        print(f"pyelastica failed to run ({type(exc).__name__}: {exc}): no comparison")
        return 0
    amp = max(abs(v) for v in a_ours)
    dev = max(abs(p - q) for p, q in zip(a_pe, a_ours)) / amp
    dev_dt = max(abs(p - q) for p, q in zip(a_pe, a_pe2)) / amp
    dev_wrong = max(abs(p - q) for p, q in zip(a_wrong, a_ours)) / amp
    print(f"PyElastica free rod: {s_pe} position-Verlet steps, {t_pe * 1e3:.1f} ms; "
          f"a(T/4..T) = {', '.join(f'{v:.5f}' for v in a_pe)}")
    print(f"agreement of a(t), max |PyElastica - lamsa| / max |a|: {dev:.2e} "
          f"(PyElastica at dt/2 ({s_pe2} steps) vs dt: {dev_dt:.1e}; with the opposite rest "
          f"curvature sign: {dev_wrong:.2f})")
    ok = dev < 0.05 and dev_wrong > 10 * dev
    print("same physics: " + ("yes (the curvature sign and set-up agree)" if ok else
                              "NO: the two set-ups disagree, the ratios below are void"))
    print(f"ratio PyElastica / lamsa, same free-rod problem: {t_pe / t_free:.1f}")
    print(f"ratio PyElastica free rod / lamsa full jump (a lower bound for the full jump): "
          f"{t_pe / t_full:.1f}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
