"""Benchmark: one non-linear jump (K = 3, beta = 10, tau = 0.05, N = 64, to lift-off)
against PyElastica (optional dependency ``pyelastica``) for the same rod.

PyElastica integrates an extensible, shearable Cosserat rod with explicit position Verlet;
its step is limited by the stretch waves, so it is set up with the same length, mass per
length, bending stiffness, natural curvature, gravity and number of elements (64), a slender
radius r = l/100 (stretch strain ~1e-4: nearly inextensible), dt = 0.5 dl/c with c the bar
wave speed, and run for the same simulated time T_jump, released from the flattened rod.
Contact and the latch are not reproduced on the PyElastica side (it has no exact
bilateral-to-unilateral end constraint); the comparison is equal resolution and equal
simulated time.  Prints our time, PyElastica's, and the ratio.
"""

from __future__ import annotations

import time

import numpy as np

from lamsa.core.rod import nonlinear_jump


def ours(K=3.0, beta=10.0, tau=0.05, N=64, repeat=5):
    nonlinear_jump(K, beta, tau, 0.0, n_segments=N, flight=False)  # compile / cache load
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = nonlinear_jump(K, beta, tau, 0.0, n_segments=N, flight=False)
        best = min(best, time.perf_counter() - t0)
    return r, best


def pyelastica_time(K, beta, N, t_final):
    import elastica as ea

    class Sim(ea.BaseSystemCollection, ea.Forcing):
        pass

    sim = Sim()
    radius = 0.01
    area = np.pi * radius**2
    inertia = np.pi * radius**4 / 4
    density = 1.0 / area  # mass per length 1
    E = 1.0 / inertia  # bending stiffness E I = 1: time unit as ours
    rod = ea.CosseratRod.straight_rod(N, np.zeros(3), np.array([1.0, 0.0, 0.0]),
                                      np.array([0.0, 0.0, 1.0]), 1.0, radius, density,
                                      youngs_modulus=E, shear_modulus=E / 1.5)
    rod.rest_kappa[1, :] = K  # natural curvature in the x-z plane [1/l]
    sim.append(rod)
    sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.array([0.0, 0.0, -K / beta]))
    sim.finalize()
    c = np.sqrt(E / density)
    dt = 0.5 * (1.0 / N) / c
    steps = int(np.ceil(t_final / dt))
    t0 = time.perf_counter()
    ea.integrate(ea.PositionVerlet(), sim, t_final, steps, progress_bar=False)
    return time.perf_counter() - t0, steps


def main() -> int:
    r, t_ours = ours()
    print(f"lamsa rod: K=3, beta=10, tau=0.05, N=64 -> T_jump={r.t_jump:.5f}, "
          f"efficiency={r.efficiency_percent:.3f} %, steps={int(round(r.t_jump / r.dt))}, "
          f"time {t_ours * 1e3:.1f} ms")
    try:
        import elastica  # noqa: F401
    except ImportError:
        print("pyelastica unavailable (pip install pyelastica); ratio: n/a "
              f"(lamsa time {t_ours * 1e3:.1f} ms)")
        return 0
    try:
        pyelastica_time(3.0, 10.0, 16, 0.01)  # warm up its numba kernels
        t_pe, steps = pyelastica_time(3.0, 10.0, 64, r.t_jump)
    except Exception as exc:  # an incompatible PyElastica API
        print(f"pyelastica failed to run ({type(exc).__name__}: {exc}); ratio: n/a")
        return 0
    print(f"PyElastica: 64 elements, {steps} position-Verlet steps to T={r.t_jump:.5f}: "
          f"{t_pe * 1e3:.1f} ms")
    print(f"ratio PyElastica / lamsa = {t_pe / t_ours:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
