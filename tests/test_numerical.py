"""Independent method-of-lines solver of the released shell (lamsa.core.shell.numerical).

Checks of the solver against itself and against exact properties of the PDE
(SI eq:linearized_beam_damped, eq:bcs_linear, eq:discont_3rd_deriv_dyn, eq:Z0,
eqn:ZdotIC): static equilibrium, initial and final reaction, symmetry, boundary
conditions, energy balance, convergence rates in the basis degree and in the time step,
the two reaction formulas against each other.  The cross-check against the modal
solution lives with the modal tests.
"""

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lamsa.core.shell import numerical as nm
from lamsa.core.shell import statics


def _latched(T):
    return np.ones_like(np.asarray(T, dtype=float))


# --------------------------------------------------------------------- discretisation
def test_discrete_spectrum_matches_simply_supported_half_beam():
    """The discrete eigenvalues approximate the symmetric modes (n pi)^4, n odd, of the
    pinned beam; the resolved ones to ~1e-12 (Galerkin eigenvalues converge spectrally).
    This uses the analytic spectrum only as a check of the discretisation."""
    disc = nm.discretise(64)
    n = 2 * np.arange(disc.lam.size) + 1
    rel = disc.lam / (n * np.pi) ** 4 - 1.0
    # modes up to n ~ N are resolved; 1e-10: rounding of the eigen-solver for
    # lambda_k / lambda_1 up to 1e8 (measured ~1e-12)
    assert np.all(np.abs(rel[:30]) < 1e-10)
    # Galerkin eigenvalues are upper bounds (Rayleigh-Ritz); 1e-12 allows rounding
    assert np.all(rel > -1e-12)
    assert np.all(np.diff(disc.lam) > 0)


@pytest.mark.parametrize("rate", [0.3 - 2.0j, -1.0 + 39.0j, -0.5 + 41.0j, -2.0 + 4e3j])
def test_duhamel_weights_exact_for_polynomials(rate):
    """sum_i W_i p(s_i) = int_0^h e^{r (h-s)} p(s) ds for polynomials of degree <= m, on both
    sides of the quadrature / recursion switch |r h/2| = 20 (h = 1 here)."""
    w = nm._Weights(8)
    h = 1.0
    r = np.array([rate])
    E, Wr, Wi = w.get(r, h, 0)
    W = Wr + 1j * Wi
    s = 0.5 * h * (1 + w.x)
    assert E[0] == pytest.approx(np.exp(rate * h), rel=1e-15)
    mp.mp.dps = 40
    rr, hh = mp.mpc(rate), mp.mpf(h)
    for j in (0, 3, 8):
        # closed form j!/r^(j+1) (e^{rh} - sum_k (rh)^k/k!), evaluated with 40 digits
        exact = mp.factorial(j) / rr ** (j + 1) * (
            mp.exp(rr * hh) - sum((rr * hh) ** k / mp.factorial(k) for k in range(j + 1)))
        got = W[0] @ s**j
        # 1e-14: rounding of the weights (moments of size <= h)
        assert abs(got - complex(exact)) <= 1e-14 * max(1.0, abs(complex(exact)))


# --------------------------------------------------------------------- statics
@pytest.mark.parametrize("sign", [-1, 1])
@pytest.mark.parametrize("beta", [0.15, 1.0, 30.0])
def test_static_equilibrium_preserved_when_latched(beta, sign):
    """f = 1 (no release): Z0 (SI eq:Z0, a quartic) is the exact Galerkin equilibrium and
    the exact propagator keeps it."""
    sol = nm.solve_mol(beta, 0.1, 1.0, sign=sign, protocol=_latched, t_end=0.5, n_grid=32)
    X = np.linspace(0, 1, 17)
    scale = np.abs(statics.static_shape(X, beta, sign)).max()
    # rounding only: 1e-13 of the shape scale
    np.testing.assert_allclose(sol.shape(X, 0.5), statics.static_shape(X, beta, sign),
                               rtol=0, atol=1e-13 * scale)
    R0 = statics.static_reaction(beta, sign)
    # 1e-9: the force balance sums m_k lambda_k u_k over modes with lambda up to 1e16,
    # rounding of the exact equilibrium accumulates to ~1e-11 over the steps
    np.testing.assert_allclose(sol.R, R0, rtol=0, atol=1e-9 * max(1.0, abs(R0)))
    assert np.abs(sol.V).max() < 1e-12  # rounding


@pytest.mark.parametrize("sign", [-1, 1])
def test_initial_state_is_latched_shape_at_rest(sign):
    """Z(X, 0) = Z0, Z_T(X, 0) = 0 (SI eqn:ZdotIC), R(0) = 1/(2 beta) - F0/2, E(0) = E0."""
    beta = 2.3
    sol = nm.solve_mol(beta, 0.01, 0.5, sign=sign, t_end=0.01, n_grid=24)
    X = np.linspace(0, 1, 13)
    np.testing.assert_allclose(sol.shape(X, 0.0), statics.static_shape(X, beta, sign),
                               atol=1e-15)  # rounding
    np.testing.assert_allclose(sol.shape(X, 0.0, time_derivative=1), 0.0, atol=1e-15)
    R0 = 0.5 / beta - 0.5 * statics.latch_force(beta, sign)
    assert sol.R[0] == pytest.approx(R0, rel=1e-12)  # rounding
    assert sol.energy(0.0) == pytest.approx(statics.stored_energy(beta, sign), rel=1e-12)


# --------------------------------------------------------------------- properties
@settings(max_examples=6, deadline=None)
@given(beta=st.floats(0.15, 30.0), tau=st.floats(1e-3, 3.0), H=st.floats(0.0, 10.0),
       sign=st.sampled_from([-1, 1]), T=st.floats(0.0, 0.2))
# a damping this small once overflowed the block-length estimate 30/(decay h)
@example(beta=1.0, tau=1.0, H=1.1125369292536007e-308, sign=-1, T=0.0)
# a fast release: 1.43e-6 against the former fixed 1e-6 (see natural_bc_tolerance)
@example(beta=1.0, tau=0.0078125, H=0.0, sign=-1, T=0.125)
def test_symmetry_and_boundary_conditions(beta, tau, H, sign, T):
    """Z(X) = Z(1 - X); Z(0) = Z(1) = 0 exactly (essential); Z_X(1/2) = 0 (symmetry);
    Z_XX(0) = s is natural (weak), satisfied to discretisation accuracy."""
    N = 48
    sol = nm.solve_mol(beta, tau, H, sign=sign, t_end=0.2, n_grid=N)
    X = np.linspace(0, 0.5, 9)
    np.testing.assert_allclose(sol.shape(X, T), sol.shape(1 - X, T), atol=1e-15)
    assert abs(sol.shape([0.0, 1.0], T)).max() < 1e-15
    assert abs(sol.shape([0.5], T, 1)[0]) < 1e-13
    F0 = statics.latch_force(beta, sign)
    assert abs(sol.shape([0.0], T, 2)[0] - sign) < natural_bc_tolerance(F0, tau, N)


#: measured max over T in [0, 0.2] of |Z_XX(0) - s| tau N^4/|F0| at N = 48: 0.022-0.024 for
#: beta in {0.15, 1, 30}, tau in {1e-3, 7.8e-3, 0.1, 3}, H in {0, 10}, both signs
NATURAL_BC_CONSTANT = 0.024


def natural_bc_tolerance(F0: float, tau: float, N: int) -> float:
    """Bound on the Galerkin residual of the natural condition Z_XX(0) = s at degree N.

    The release starts with the load rate F0 f'(0) = -F0/tau, which sets the shell into
    free vibration with modal amplitudes ~ |F0|/(tau n^6 pi^6) (the quasi-static part, a
    quartic, is exact in the basis).  The degree-N basis resolves these modes only up to
    n ~ N, and the weakly imposed Z_XX(0) = s is missed by ~ C |F0|/(tau N^4)
    (test_natural_bc_residual_converges checks both the 1/tau and the N^-4 law).  The
    former fixed tolerance 1e-6 ignored the 1/tau: it held for tau >~ 0.1 and failed for
    the fast releases the strategy also draws (1.43e-6 at tau = 2^-7, 3e-5 at tau = 1e-3).
    Factor 2 over the measured constant: its spread over the parameters, the N^-4 fit.
    """
    return 2 * NATURAL_BC_CONSTANT * abs(F0) / (tau * N**4)


def test_natural_bc_residual_converges():
    """The natural-condition residual |Z_XX(0) - s| is a discretisation error: it falls as
    N^-4 with the basis degree and grows as 1/tau (the free vibration excited by the load
    rate F0/tau), as natural_bc_tolerance says (the hypothesis example beta = 1,
    tau = 2^-7, H = 0, T = 0.125 that gave 1.43e-6 at N = 48)."""
    beta, H, sign = 1.0, 0.0, -1
    Ts = np.linspace(0.0, 0.2, 21)

    def residual(tau, N):
        sol = nm.solve_mol(beta, tau, H, sign=sign, t_end=0.2, n_grid=N)
        return max(abs(sol.shape([0.0], t, 2)[0] - sign) for t in Ts)

    Ns = np.array([24, 32, 48, 64, 96])
    errs = np.array([residual(2.0**-7, N) for N in Ns])
    slope = np.polyfit(np.log(Ns), np.log(errs), 1)[0]
    # measured -4.0 (p-version convergence of the second derivative at the boundary for
    # modal amplitudes ~ n^-6); -3.5 leaves room for the pre-asymptotic N = 24
    assert slope < -3.5
    taus = np.array([1e-3, 2.0**-7, 0.1, 1.0])
    errs_tau = np.array([residual(t, 48) for t in taus])
    slope_tau = np.polyfit(np.log(taus), np.log(errs_tau), 1)[0]
    assert slope_tau == pytest.approx(-1.0, abs=0.05)  # measured -1.00
    F0 = statics.latch_force(beta, sign)
    assert (errs_tau <= natural_bc_tolerance(F0, taus, 48)).all()


def test_energy_balance_undamped():
    """H = 0: E(T) - E0 = int_0^T F0 f(t) Z_T(1/2, t) dt (work of the point force; the
    energy is SI eq:stored_energy's functional plus the kinetic energy)."""
    beta, tau = 1.0, 0.1
    sol = nm.solve_mol(beta, tau, 0.0, t_end=0.4, n_grid=48, dt_max=1e-4)
    F0 = statics.latch_force(beta)
    power = F0 * sol.f * sol.Zt_centre
    for T in (0.1, 0.25, 0.4):
        i = int(np.argmin(abs(sol.T - T)))
        work = np.trapezoid(power[: i + 1], sol.T[: i + 1])
        dE = sol.energy(sol.T[i]) - sol.energy(0.0)
        # 1e-7: trapezoid rule for the work with dt = 1e-4 (the energy itself is exact)
        assert dE == pytest.approx(work, abs=1e-7)
    # the release does work: the energy falls (the latch force does negative work)
    assert sol.energy(0.4) < sol.energy(0.0)


def test_long_time_limit_damped():
    """H > 0: the shell settles in the unlatched static shape, R -> 1/(2 beta), V -> 0."""
    beta = 1.0
    sol = nm.solve_mol(beta, 0.1, 5.0, t_end=6.0, n_grid=32, dt_max=5e-3)
    X = np.linspace(0, 1, 11)
    # transients decay as exp(-H T/2) = 3e-7 at T = 6
    assert sol.R[-1] == pytest.approx(0.5 / beta, abs=1e-5)
    assert abs(sol.V[-1]) < 1e-5
    np.testing.assert_allclose(sol.shape(X, 6.0), statics.quasi_static_shape(X, beta),
                               atol=1e-6)


# --------------------------------------------------------------------- reaction
def test_force_balance_reaction_vs_direct_third_derivative():
    """R from the integrated force balance and Z_XXX(0) from the spectral derivative
    agree, the difference shrinking with the basis degree; the balance converges much
    faster (the direct pointwise third derivative is the noisy one)."""
    kw = dict(beta=1.0, tau=0.1, H=1.0, t_end=0.3)
    sols = {N: nm.solve_mol(**kw, n_grid=N) for N in (24, 48, 96)}
    m = sols[24].T > 0.05
    diff = [np.abs(s.R - s.R_direct)[m].max() for s in sols.values()]
    # measured 4.5e-3, 1.5e-3, 4.8e-4: the direct value converges like ~N^-1.5
    assert diff[0] < 1e-2 and diff[2] < diff[1] < diff[0]
    drift_balance = np.abs(sols[48].R - sols[96].R)[m].max()
    drift_direct = np.abs(sols[48].R_direct - sols[96].R_direct)[m].max()
    # measured ratio 0.11 (max over T > 0.05); the balance converges like N^-2 or faster
    assert drift_balance < 0.3 * drift_direct


# --------------------------------------------------------------------- convergence
def test_grid_convergence_rate_of_shape():
    """Error of Z(., T) against a fine basis falls like N^-6 (the release at finite rate
    excites modes with amplitudes ~ n^-6: the solution has finite regularity, so the
    spectral Galerkin converges algebraically, docs/numerical.md)."""
    kw = dict(beta=1.0, tau=0.1, H=1.0, t_end=0.2)
    X = np.linspace(0, 1, 41)
    ref = nm.solve_mol(**kw, n_grid=128).shape(X, 0.2)
    Ns = np.array([12, 16, 24, 32, 48])
    err = [np.abs(nm.solve_mol(**kw, n_grid=int(N)).shape(X, 0.2) - ref).max() for N in Ns]
    slope = np.polyfit(np.log(Ns), np.log(err), 1)[0]
    # measured -6.0; -5 is the order predicted by the n^-6 mode amplitudes
    assert slope < -5.0


@pytest.mark.parametrize("degree", [2, 4])
def test_time_step_convergence_rate(degree):
    """With the exact modal propagator the only time error is the interpolation of f by
    a degree-m polynomial on each step: O(h^(m+1))."""
    kw = dict(beta=1.0, tau=0.4, H=1.0, t_end=0.4, n_grid=24)
    X = np.linspace(0, 1, 21)
    ref = nm.solve_mol(**kw, dt_max=0.005).shape(X, 0.4)
    hs = np.array([0.1, 0.05, 0.025])
    err = [np.abs(nm.solve_mol(**kw, dt_max=h, f_degree=degree, f_rtol=1e300).shape(X, 0.4)
                  - ref).max() for h in hs]
    slope = np.polyfit(np.log(hs), np.log(err), 1)[0]
    # expected m + 1 (Chebyshev interpolation); +-0.7 for the pre-asymptotic range
    assert abs(slope - (degree + 1)) < 0.7 or slope > degree + 1


# --------------------------------------------------------------------- lift-off
@pytest.mark.parametrize("beta,tau,H", [(10.0, 0.01, 0.1), (1.0, 0.1, 1.0)])
def test_liftoff_reference_cases(beta, tau, H):
    """Lift-off is a sign change of R with R(T_jump) = 0; the two-basis error estimate is
    below 1e-5 relative; efficiency = 100 V^2/2 / E0."""
    lo = nm.liftoff_mol(beta, tau, H, n_grid=96)  # error estimate against N' = 64, 80
    assert lo.jumped and lo.success
    assert lo.error_estimate < 3e-5 * lo.t_jump  # measured 1.3e-5 / 2e-6 relative
    fine = nm.liftoff_mol(beta, tau, H, n_grid=192, error_estimate=False)
    # the two-basis estimate is conservative: the N = 96 result is closer than that to
    # the N = 192 one (measured 7e-7 / 2e-7 relative)
    assert abs(lo.t_jump - fine.t_jump) <= lo.error_estimate
    assert abs(lo.velocity - fine.velocity) <= max(lo.velocity_error_estimate, 1e-12)
    sol = nm.solve_mol(beta, tau, H, t_end=lo.t_jump * 1.01, n_grid=96)
    assert np.all(sol.R[sol.T < lo.t_jump] > 0)  # first zero (on the sampling)
    assert sol.reaction(lo.t_jump) == pytest.approx(0.0, abs=1e-9)  # brentq tolerance
    assert lo.velocity > 0
    E0 = statics.stored_energy(beta)
    assert lo.efficiency_percent == pytest.approx(100 * lo.velocity**2 / 2 / E0, rel=1e-14)


def test_no_liftoff_when_release_is_slow():
    """beta = 0.15 < beta_crit ~ 0.19 with H = 1: the shell does not jump (SI Fig. S3)."""
    lo = nm.liftoff_mol(0.15, 1.0, 1.0, t_max=3.0, n_grid=24, dt_max=2e-3)
    assert not lo.jumped and math.isnan(lo.t_jump) and math.isnan(lo.efficiency_percent)


# --------------------------------------------------------------------- protocols
def test_protocol_forms_agree():
    """protocol=None (exponential), a plain callable and a ReleaseProtocol give the same
    solution; tau = 0 equals the step protocol."""
    release = pytest.importorskip("lamsa.core.release")
    kw = dict(t_end=0.1, n_grid=24)
    a = nm.solve_mol(1.0, 0.05, 0.5, **kw)
    b = nm.solve_mol(1.0, 0.05, 0.5, protocol=lambda T: np.exp(-T / 0.05), **kw)
    c = nm.solve_mol(1.0, 0.05, 0.5, protocol=release.exponential(0.05), **kw)
    np.testing.assert_allclose(b.R, a.R, rtol=0, atol=1e-13)  # same arithmetic
    np.testing.assert_allclose(c.R, a.R, rtol=0, atol=1e-13)
    s0 = nm.solve_mol(1.0, 0.0, 0.5, **kw)
    s1 = nm.solve_mol(1.0, 0.0, 0.5, protocol=release.step(), **kw)
    np.testing.assert_allclose(s1.R[1:], s0.R[1:], rtol=0, atol=1e-12)


def test_kinked_protocol_is_resolved():
    """A linear ramp (kink at T = tau, SI eq:linear) stepped with the kink as a step end,
    and a callable without kink information (adaptive halving), agree."""
    tau = 0.03
    ramp = lambda T: np.clip(1 - np.asarray(T) / tau, 0, 1)  # noqa: E731

    class Ramp:
        kinks = (tau,)
        t_end = tau

        def value(self, T):
            return ramp(T)

    kw = dict(t_end=0.1, n_grid=24, dt_max=7e-3)
    a = nm.solve_mol(1.0, tau, 0.5, protocol=Ramp(), **kw)
    X = np.linspace(0, 1, 11)
    b = nm.solve_mol(1.0, tau, 0.5, protocol=ramp, **kw)
    # 1e-10: halving stops at the kink to f_rtol; the jump of f' is localised in a step
    # of length <= 1e-12 / (resolution) -- measured 1e-13
    np.testing.assert_allclose(b.shape(X, 0.1), a.shape(X, 0.1), atol=1e-10)


def test_invalid_input():
    with pytest.raises(ValueError, match="beta"):
        nm.solve_mol(0.0, 0.1, 1.0)
    with pytest.raises(ValueError, match="tau"):
        nm.solve_mol(1.0, -0.1, 1.0)
    with pytest.raises(ValueError, match="f\\(0\\) = 1"):
        nm.solve_mol(1.0, 0.1, 1.0, protocol=lambda T: 0.5 + 0 * T)
    with pytest.raises(ValueError, match="sign"):
        nm.solve_mol(1.0, 0.1, 1.0, sign=0)
    with pytest.raises(ValueError, match="n_grid"):
        nm.solve_mol(1.0, 0.1, 1.0, n_grid=3)


# --------------------------------------------------------------------- slow
@pytest.mark.slow
@pytest.mark.parametrize("beta,tau,H", [(10.0, 1e-3, 0.0), (0.3, 1e-3, 1.0), (30.0, 3.0, 0.0)])
def test_liftoff_converges_in_basis_degree(beta, tau, H):
    """T_jump from N = 128 and N = 256 agree to 1e-5 relative over the hard corners
    (fast release excites high modes; measured <= 8e-6)."""
    a = nm.liftoff_mol(beta, tau, H, n_grid=128, error_estimate=False)
    b = nm.liftoff_mol(beta, tau, H, n_grid=256, error_estimate=False)
    assert a.jumped and b.jumped
    assert a.t_jump == pytest.approx(b.t_jump, rel=1e-5)
