"""The latch mechanism coupled to the non-linear rod (beyond the paper; docs/latch.md, 3).

The latch of :mod:`lamsa.core.latch` presses on the centre node of the discrete,
inextensible rod of :mod:`lamsa.core.rod`.  The contact is a holonomic constraint between
the centre node's height and the latch's position,

    c(q) = z_c - (y_L(X) - y_L(X_0)) = 0,

added to the rod's RATTLE integrator (edges and floor contacts, docs/nonlinear.md) with
its own multiplier F (the vertical push of the latch on the centre, >= 0).  With Coulomb
friction the constraint is not ideal: the multiplier acts on z_c with -F (down) and on
the latch with +F q, q = (p - mu)/(1 + mu p), p = y_L'(X) (the same contact forces as
for the point mass and the shell; the horizontal component of the contact force on the
body is taken by the symmetry of the rod, whose centre node does not move sideways).
The latch, of mass M (rod mass 1), moves under its motor F_h m(V) (implicit in the
second half kick, like the rod's drag) and F q.

Each step solves a bordered tridiagonal system: the rod's tridiagonal system of
[contact 0, edges, contact N] plus one row/column for F (which couples only to the two
edges at the centre node), by two Thomas solves and a Schur complement.  The contact
ends when the position-level multiplier would pull (F < 0: the surface outruns the body,
``separation``) or the latch passes the surface's edge (``edge``); the step in which this
happens is taken without the latch, and the rod continues with
:func:`lamsa.core.rod_kernels.integrate` and no latch force until lift-off.

Units inside: rod units (lengths l, time t0, forces E I/l^2).  The latch's lengths given
in the shell's height unit l^2 kappa0 = K l are scaled by K here; results are reported
in the shell's (linear) units, like :class:`lamsa.core.rod.NonlinearJump`'s
``*_linear_units``, so that rod and shell runs compare directly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .rod_kernels import (
    _drag_power,
    _forces,
    _kick_system,
    _tangents,
    _thomas,
    bending_energy_profiled,
)

__all__ = ["integrate_latched", "EVENTS", "SERIES"]

#: event codes of :func:`integrate_latched`
EVENTS = {0: "none", 1: "liftoff", 2: "separation", 3: "edge", 4: "stuck", 5: "jam",
          -1: "newton"}
#: columns of the series
SERIES = ("R0", "RN", "Vcom", "zcom", "Ebend", "Egrav", "Ekin", "Ediss", "Wbody", "zc", "F",
          "X", "V", "Wmotor", "Wfric", "q")

# Slopes beyond this count as vertical (the circle's edge), as in lamsa.core.latch.
_P_CAP = 1e6
_XI_MAX = 1.0 / math.sqrt(1.0 + 1.0 / _P_CAP**2)


@njit(cache=True)
def _surface(kind, R, D, xe, X):
    """(y_L(X), y_L'(X)) of the parabola (kind 0) or the circle (kind 1), lamsa.core.latch."""
    xi = min(X, xe) - D
    if xi < 0.0:
        xi = 0.0
    if kind == 0:
        return 0.5 * xi * xi / R, xi / R
    y = xi * xi / (R + math.sqrt(max(R * R - xi * xi, 0.0)))
    xc = min(xi, _XI_MAX * R)
    return y, xc / math.sqrt(R * R - xc * xc)


@njit(cache=True)
def _motor(kind, F, Vmax, V):
    """Motor force per holding force: 0 linear, 1 constant, 2 none (a given speed)."""
    if kind == 2:
        return 0.0
    if kind == 1:
        return F
    return F * max(0.0, 1.0 - V / Vmax)


@njit(cache=True)
def _bordered(sa, sb, sc, rhs, col, row, corner, rc, ic, dl, tmp):
    """Solve [[T, col], [row, corner]] [dl, d] = [rhs, rc] (T tridiagonal; col, row nonzero
    at ic and ic + 1 only); returns (d, Schur complement)."""
    _thomas(sa, sb, sc, rhs, dl)
    _thomas(sa, sb, sc, col, tmp)
    schur = corner - (row[ic] * tmp[ic] + row[ic + 1] * tmp[ic + 1])
    d = (rc - (row[ic] * dl[ic] + row[ic + 1] * dl[ic + 1])) / schur
    for k in range(dl.shape[0]):
        dl[k] -= tmp[k] * d
    return d, schur


@njit(cache=True)
def integrate_latched(x, z, vx, vz, m, ds, kappa, B, g, H, dt, ic, n_max, newton_tol,
                      state, geo, inv_mass, hold, motor, mu):
    """Advance the rod pressed by the latch with RATTLE until an event or ``n_max`` steps.

    Parameters
    ----------
    x, z, vx, vz : ndarray (N+1,)
        Node positions and velocities (updated in place: the last accepted time).
    m, ds, kappa, B, g, H :
        As :func:`lamsa.core.rod_kernels.integrate`.
    state : ndarray (9,)
        In/out: latch X, V, centre velocity multiplier of the last step (nan at the
        start), the two end velocity multipliers, accumulated damping loss, latch work on
        the body, motor work, friction loss.
    geo : ndarray (5,)
        kind (0 parabola, 1 circle), R, D, x_end, y_L(X_0) (rod units).
    inv_mass : float
        1/M (0: a prescribed latch path).
    hold : float
        F_h, the latched force [E I/l^2] (the motor's unit).
    motor : ndarray (3,)
        kind (0 linear, 1 constant, 2 none), F, V_max.
    mu : float
        Friction coefficient.

    Returns
    -------
    n_done, event, series (n_max+1, 16), F at the last sample
        ``event`` (EVENTS): 1 lift-off, 2 separation, 3 edge (the step n_done -> n_done+1
        was not taken; the state is at n_done), 4 stuck (the latch stopped and static
        friction holds it), 5 jam, -1 Newton failure, 0 n_max reached.
    """
    n = x.shape[0] - 1
    nc = n + 2
    w = 1.0 / m
    h = 0.5 * dt * dt
    kind = int(geo[0])
    R = geo[1]
    D = geo[2]
    xe = geo[3]
    y0 = geo[4]
    mkind = int(motor[0])
    mF = motor[1]
    mV = motor[2]
    series = np.full((n_max + 1, 16), np.nan)
    fx = np.empty(n + 1)
    fz = np.empty(n + 1)
    tx = np.empty(n + 1)
    tz = np.empty(n + 1)
    xs = np.empty(n + 1)
    zs = np.empty(n + 1)
    xn = np.empty(n + 1)
    zn = np.empty(n + 1)
    dxe = np.empty(n)
    dze = np.empty(n)
    lam = np.zeros(nc)
    dl = np.empty(nc)
    tmp = np.empty(nc)
    sa = np.empty(nc)
    sb = np.empty(nc)
    sc = np.empty(nc)
    rhs = np.empty(nc)
    col = np.zeros(nc)
    row = np.zeros(nc)
    vhx = np.empty(n + 1)
    vhz = np.empty(n + 1)
    cxx = np.empty(n + 1)
    cxz = np.empty(n + 1)
    czz = np.empty(n + 1)
    # implicit-drag factors of the second half kick (constant: H and dt do not change)
    an_ = np.empty(n + 1)
    at_ = np.empty(n + 1)
    for j in range(n + 1):
        an_[j] = 1.0 / (1.0 + 0.5 * dt * H[j])
        at_[j] = 1.0 / (1.0 + 0.25 * dt * H[j])
    X = state[0]
    V = state[1]
    muc = state[2]
    mu0 = state[3]
    mun = state[4]
    ediss = state[5]
    wbody = state[6]
    wmot = state[7]
    wfric = state[8]
    lc = hold if math.isnan(muc) else muc
    _forces(x, z, m, kappa, B, ds, g, 0.0, ic, fx, fz)
    _tangents(x, z, tx, tz)
    pdrag = _drag_power(vx, vz, m, tx, tz, H)
    event = 0
    step = 0
    Fs = np.nan
    while True:
        ek = 0.0
        eg = 0.0
        vcom = 0.0
        zcom = 0.0
        for j in range(n + 1):
            ek += 0.5 * m[j] * (vx[j] * vx[j] + vz[j] * vz[j])
            eg += m[j] * g * z[j]
            vcom += m[j] * vz[j]
            zcom += m[j] * z[j]
        series[step, 2] = vcom
        series[step, 3] = zcom
        series[step, 4] = bending_energy_profiled(x, z, kappa, B, ds)
        series[step, 5] = eg
        series[step, 6] = ek
        series[step, 7] = ediss
        series[step, 8] = wbody
        series[step, 9] = z[ic]
        series[step, 11] = X
        series[step, 12] = V
        series[step, 13] = wmot
        series[step, 14] = wfric
        if step >= n_max:
            break
        # ---- first half kick + drift; the latch under its motor (explicit)
        for j in range(n + 1):
            vt = vx[j] * tx[j] + vz[j] * tz[j]
            adx = -H[j] * (vx[j] - 0.5 * vt * tx[j])
            adz = -H[j] * (vz[j] - 0.5 * vt * tz[j])
            xs[j] = x[j] + dt * vx[j] + h * (w[j] * fx[j] + adx)
            zs[j] = z[j] + dt * vz[j] + h * (w[j] * fz[j] + adz)
        m_old = _motor(mkind, mF, mV, V)
        Xs = X + dt * V + h * inv_mass * hold * m_old
        y_old, p_old = _surface(kind, R, D, xe, X)
        q_old = (min(p_old, _P_CAP) - mu) / (1.0 + mu * min(p_old, _P_CAP))
        for i in range(n):
            dxe[i] = x[i + 1] - x[i]
            dze[i] = z[i + 1] - z[i]
        for k in range(nc):
            lam[k] = 0.0
        ok = False
        jam = False
        Xn = Xs
        for _it in range(50):
            for j in range(n + 1):
                gx = 0.0
                gz = 0.0
                if j > 0:
                    gx += 2.0 * lam[j] * dxe[j - 1]
                    gz += 2.0 * lam[j] * dze[j - 1]
                if j < n:
                    gx -= 2.0 * lam[j + 1] * dxe[j]
                    gz -= 2.0 * lam[j + 1] * dze[j]
                if j == 0:
                    gz += lam[0]
                if j == n:
                    gz += lam[n + 1]
                if j == ic:
                    gz += lc
                xn[j] = xs[j] - h * w[j] * gx
                zn[j] = zs[j] - h * w[j] * gz
            Xn = Xs + h * inv_mass * q_old * lc
            yn, pn = _surface(kind, R, D, xe, Xn)
            res = 0.0
            for i in range(n):
                Dx = xn[i + 1] - xn[i]
                Dz = zn[i + 1] - zn[i]
                gi = Dx * Dx + Dz * Dz - ds * ds
                res = max(res, abs(gi) / (ds * ds))
                k = i + 1
                rhs[k] = -gi
                sb[k] = -4.0 * h * (w[i] + w[i + 1]) * (Dx * dxe[i] + Dz * dze[i])
                sc[k] = 4.0 * h * w[i + 1] * (Dx * dxe[i + 1] + Dz * dze[i + 1]) if i < n - 1 else 0.0
                sa[k] = 4.0 * h * w[i] * (Dx * dxe[i - 1] + Dz * dze[i - 1]) if i > 0 else 0.0
                if i == 0:
                    sa[k] = 2.0 * h * w[0] * Dz
                if i == n - 1:
                    sc[k] = -2.0 * h * w[n] * Dz
                if i == ic - 1:
                    col[k] = -2.0 * h * w[ic] * Dz
                elif i == ic:
                    col[k] = 2.0 * h * w[ic] * Dz
            rhs[0] = -zn[0]
            sb[0] = -h * w[0]
            sc[0] = 2.0 * h * w[0] * dze[0]
            rhs[n + 1] = -zn[n]
            sb[n + 1] = -h * w[n]
            sa[n + 1] = -2.0 * h * w[n] * dze[n - 1]
            sa[0] = 0.0
            sc[n + 1] = 0.0
            cres = zn[ic] - (yn - y0)
            res = max(res, abs(zn[0]) / ds, abs(zn[n]) / ds, abs(cres) / ds)
            if res < newton_tol:
                ok = True
                break
            row[ic] = -2.0 * h * w[ic] * dze[ic - 1]
            row[ic + 1] = 2.0 * h * w[ic] * dze[ic]
            corner = -h * w[ic] - h * inv_mass * min(pn, _P_CAP) * q_old
            d, schur = _bordered(sa, sb, sc, rhs, col, row, corner, -cres, ic, dl, tmp)
            if not schur < 0.0:
                jam = True
                break
            for k in range(nc):
                lam[k] += dl[k]
            lc += d
        if jam or not ok:
            # no contact force holds the body on the surface: past the edge within this
            # step, or a tensile force (the surface outran the body, e.g. a very fast
            # latch) is a release, not a jam
            if Xn >= xe or lc < 0.0:
                series[step, 10] = hold if math.isnan(muc) else muc
                event = 3 if Xn >= xe else 2
            else:
                event = 5 if jam else -1
            break
        # ---- reactions and latch force at time step*dt (mean of the two multipliers)
        if math.isnan(mu0):
            r0 = -lam[0]
            rn = -lam[n + 1]
        else:
            r0 = -0.5 * (lam[0] + mu0)
            rn = -0.5 * (lam[n + 1] + mun)
        Fs = lc if math.isnan(muc) else 0.5 * (lc + muc)
        series[step, 0] = r0
        series[step, 1] = rn
        series[step, 10] = Fs
        series[step, 15] = q_old
        if step > 0 and min(r0, rn) < 0.0:
            event = 1
            break
        if lc < 0.0:
            event = 2
            break
        if Xn >= xe:
            # the contact passes the edge within this step: the force acting at this
            # sample is the last velocity-stage one (lc would hold the body on the edge)
            series[step, 10] = hold if math.isnan(muc) else muc
            event = 3
            break
        # ---- accept positions, half-step velocities
        zc_old = z[ic]
        X_old = X
        for j in range(n + 1):
            vhx[j] = (xn[j] - x[j]) / dt
            vhz[j] = (zn[j] - z[j]) / dt
            x[j] = xn[j]
            z[j] = zn[j]
        Vh = (Xn - X) / dt
        X = Xn
        _forces(x, z, m, kappa, B, ds, g, 0.0, ic, fx, fz)
        _tangents(x, z, tx, tz)
        ynew, pnew = _surface(kind, R, D, xe, X)
        pnew = min(pnew, _P_CAP)
        q_new = (pnew - mu) / (1.0 + mu * pnew)
        # ---- second half kick: implicit drag and motor, velocity constraints
        _kick_system(x, z, tx, tz, w, an_, at_, dt, vhx, vhz, fx, fz, True, n,
                     cxx, cxz, czz, vx, vz, dxe, dze, sa, sb, sc, rhs)
        # the centre row  vz_c - p V = 0  and its column (symmetric: C is symmetric)
        for k in range(nc):
            col[k] = 0.0
            row[k] = 0.0
        row[ic] = -(cxz[ic] * dxe[ic - 1] + czz[ic] * dze[ic - 1])
        row[ic + 1] = cxz[ic] * dxe[ic] + czz[ic] * dze[ic]
        col[ic] = row[ic]
        col[ic + 1] = row[ic + 1]
        # latch: V = Vt + cL q mc, the motor implicit (linear branch, else unpowered)
        branch = mkind
        for _b in range(2):
            if branch == 0:
                aL = 1.0 / (1.0 + 0.5 * dt * inv_mass * hold * mF / mV)
                Vt = aL * (Vh + 0.5 * dt * inv_mass * hold * mF)
                cL = aL * 0.5 * dt * inv_mass
            elif branch == 1:
                Vt = Vh + 0.5 * dt * inv_mass * hold * mF
                cL = 0.5 * dt * inv_mass
            else:
                Vt = Vh
                cL = 0.5 * dt * inv_mass
            corner = -czz[ic] - pnew * cL * q_new
            rc = -(vz[ic] - pnew * Vt)
            mc, schur = _bordered(sa, sb, sc, rhs, col, row, corner, rc, ic, dl, tmp)
            Vnew = Vt + cL * q_new * mc
            if branch == 0 and Vnew > mV:
                branch = 2
                continue
            break
        for j in range(n + 1):
            gx = 0.0
            gz = 0.0
            if j > 0:
                gx += dl[j] * dxe[j - 1]
                gz += dl[j] * dze[j - 1]
            if j < n:
                gx -= dl[j + 1] * dxe[j]
                gz -= dl[j + 1] * dze[j]
            if j == 0:
                gz += dl[0]
            if j == n:
                gz += dl[n + 1]
            if j == ic:
                gz += mc
            vx[j] -= cxx[j] * gx + cxz[j] * gz
            vz[j] -= cxz[j] * gx + czz[j] * gz
        mu0 = dl[0]
        mun = dl[n + 1]
        m_new = _motor(mkind, mF, mV, Vnew)
        # ---- the ledger: latch work on the body, on the latch, friction, motor
        dW = -0.5 * (lc + mc) * (z[ic] - zc_old)
        wL = 0.5 * (lc * q_old + mc * q_new) * (X - X_old)
        wbody += dW
        wfric += -dW - wL
        wmot += 0.5 * hold * (m_old + m_new) * (X - X_old)
        pnew_d = _drag_power(vx, vz, m, tx, tz, H)
        ediss += 0.5 * dt * (pdrag + pnew_d)
        pdrag = pnew_d
        muc = mc
        step += 1
        if inv_mass > 0.0 and Vnew <= 0.0:
            # the latch stopped: static friction holds it unless the drive pushes it on
            drive = hold * _motor(mkind, mF, mV, 0.0) + q_new * mc
            V = 0.0
            if drive <= 0.0:
                event = 4
                series[step, 10] = mc
                break
        else:
            V = Vnew
    state[0] = X
    state[1] = V
    state[2] = muc
    state[3] = mu0
    state[4] = mun
    state[5] = ediss
    state[6] = wbody
    state[7] = wmot
    state[8] = wfric
    if event == 4:
        # record the stopped state (the loop left before its top)
        ek = 0.0
        eg = 0.0
        vcom = 0.0
        zcom = 0.0
        for j in range(n + 1):
            ek += 0.5 * m[j] * (vx[j] * vx[j] + vz[j] * vz[j])
            eg += m[j] * g * z[j]
            vcom += m[j] * vz[j]
            zcom += m[j] * z[j]
        series[step, 2] = vcom
        series[step, 3] = zcom
        series[step, 4] = bending_energy_profiled(x, z, kappa, B, ds)
        series[step, 5] = eg
        series[step, 6] = ek
        series[step, 7] = ediss
        series[step, 8] = wbody
        series[step, 9] = z[ic]
        series[step, 11] = X
        series[step, 12] = V
        series[step, 13] = wmot
        series[step, 14] = wfric
    return step, event, series, Fs


# =========================================================================== Python layer
from dataclasses import dataclass  # noqa: E402

#: rod steps per kernel call (the series of one call: CHUNK x 16 floats = 2.6 MB)
CHUNK = 20_000
#: work allowed in each phase, in node-steps (steps x N; docs/limits.md): a step costs
#: ~0.3-0.5 us per node, so each phase stays within ~5 s (N = 64: 156 000 steps, 7.6 time
#: units; N = 128: 78 000 steps, 0.95 time units); beyond, ``undecided`` with the reason
MAX_ROD_WORK = 10_000_000
#: the rod has no energy-bound proof of "no lift-off": after unlatching it is followed for
#: at most this long (a few periods of its first mode, T1 ~ 0.64) before ``undecided``
FREE_SPAN = 10.0
#: allowed rod resolutions for the latch (the step 0.2/N^2 makes the cost grow like N^3)
SEGMENTS_RANGE = (8, 128)
DEFAULT_SEGMENTS = 64
#: opening of the gap (in the height unit l^2 kappa0) after which a touch is a re-contact
RECONTACT_GAP = 1e-6
#: Newton tolerance of the constraints (as lamsa.core.rod)
_NEWTON_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class RodBody:
    """The non-linear rod (:mod:`lamsa.core.rod`) as a body for the latch (beyond the paper).

    Attributes
    ----------
    name : str
        ``"rod"``.
    hold : float
        F_h: the latched force of the discrete rod in the shell's force unit E I kappa0/l
        (|latch_force|/K; tends to |F0| of SI eq:discont_3rd_deriv as K -> 0).
    stored_energy : float
        E0 of the latched rod in the shell's energy unit E I kappa0^2 l (E0_rod/K^2).
    params : dict
        beta, damping (H), curvature (K), segments (N).
    latched : lamsa.core.rod.LatchedRod
    """

    name: str
    hold: float
    stored_energy: float
    params: dict
    latched: object

    @property
    def n_modes(self) -> int:
        return int(self.params["segments"])


def rod_body(beta: float, H: float = 0.1, K: float = 1.0,
             n_segments: int = DEFAULT_SEGMENTS) -> RodBody:
    """The rod of :func:`lamsa.core.rod.latched_state` (curvature K = l |kappa0|, N edges)
    as a latch body; the latched equilibrium is its initial state (docs/latch.md)."""
    from . import latch_limits as _lim
    from ._validate import check_int
    from .rod import latched_state

    beta = _lim.check("shell beta", beta)
    H = _lim.check("damping", H)
    n = check_int("segments", n_segments, minimum=SEGMENTS_RANGE[0])
    if n > SEGMENTS_RANGE[1] or n % 2:
        raise ValueError(f"segments must be even and in [{SEGMENTS_RANGE[0]}, "
                         f"{SEGMENTS_RANGE[1]}], got {n}")
    K = _lim.check("curvature", K)
    st = latched_state(K, beta, n)
    if not st.latch_force < 0:
        raise ValueError(f"the latched rod (K = {K:g}, beta = {beta:g}) needs no downward "
                         f"latch force (latch force {st.latch_force:.3g}): nothing to release")
    return RodBody("rod", -st.latch_force / K, st.stored_energy / K**2,
                   {"beta": beta, "damping": H, "curvature": K, "segments": n}, st)


def simulate_rod(body: RodBody, latch, *, dt: float = 1e-3, t_max: float = 50.0):
    """Couple ``latch`` to the rod ``body``; the same result as
    :func:`lamsa.core.latch.simulate` (a :class:`lamsa.core.latch.LatchRun`), in the
    shell's units (beyond the paper; docs/latch.md section 3).

    ``dt`` is the output sampling (the rod's own step is 0.2/N^2); ``t_max`` gives up.
    """
    from . import latch as L
    from . import latch_limits as _lim
    from . import rod as _rod
    from . import rod_kernels as _rk

    dt = _lim.check("time step dt", dt)
    t_max = _lim.check("t_max", t_max)
    p = body.params
    K, beta, Hd, n = p["curvature"], p["beta"], p["damping"], p["segments"]
    st = body.latched
    geo, mot, mu = latch.geometry, latch.motor, latch.friction
    ds = 1.0 / n
    ic = n // 2
    _, m, kap, Bj, Hn = _rod._profile_arrays(n, K, Hd)
    g = K / beta
    h_rod = _rod.default_time_step(n, 0.0)
    hold = -st.latch_force
    y0 = float(geo.height(geo.start))
    geo_arr = np.array([0.0 if geo.kind == "parabolic" else 1.0, K * geo.radius,
                        K * geo.runway, K * geo.x_end, K * y0])
    mkind = {"linear": 0, "constant": 1, "speed": 2}[mot.kind]
    if mkind == 0 and math.isinf(mot.speed):
        mkind = 1
    mot_arr = np.array([float(mkind), mot.force, K * mot.speed if mkind == 0 else 1.0])
    inv_mass = 0.0 if math.isinf(latch.mass) else 1.0 / latch.mass
    x, z = st.x.copy(), st.z.copy()
    vx = np.zeros(n + 1)
    vz = np.zeros(n + 1)
    state = np.array([K * geo.start, K * mot.initial_speed, np.nan, np.nan, np.nan,
                      0.0, 0.0, 0.0, 0.0])
    every = max(1, int(round(dt / h_rod)))
    n_total = int(math.ceil(t_max / h_rod))
    stuck, reason = L.stuck_at_start(latch)
    # ------------------------------------------------------------ contact phase
    parts = []  # (t0, series rows) of the contact phase, duplicates removed
    event, done, F_last = 0, 0, math.nan
    if not stuck:
        max_steps = MAX_ROD_WORK // n
        limit = min(n_total, max_steps)
        while done < limit:
            k = min(CHUNK, limit - done)
            nd, event, ser, F_last = integrate_latched(
                x, z, vx, vz, m, ds, kap, Bj, g, Hn, h_rod, ic, k, _NEWTON_TOL, state,
                geo_arr, inv_mass, hold, mot_arr, mu)
            keep = ser[: nd + 1] if event else ser[:nd]
            parts.append((done, keep))
            done += nd
            if event:
                break
        else:
            parts.append((done, _last_row(x, z, vx, vz, m, kap, Bj, ds, g, ic, state)))
    if stuck:
        parts.append((0, _last_row(x, z, vx, vz, m, kap, Bj, ds, g, ic, state, F=hold)))
    cser = np.concatenate([s for _, s in parts])
    cT = h_rod * np.arange(cser.shape[0])
    status, msg = "undecided", ""
    unlatch_time, unlatch_reason, T_jump = math.nan, "", math.nan
    name = EVENTS[event]
    if stuck:
        status, msg = "stuck", reason
    elif name == "stuck":
        stuck = True
        Xs = state[0] / K
        pp = float(geo.slope(Xs))
        f_s = cser[-1, 10] / hold
        reason = (f"stuck at T = {cT[-1]:.6g}: the latch stopped at X = {Xs:.6g} (slope "
                  f"p = {pp:.6g}) under the force f = {f_s:.6g} F0 and static friction holds "
                  f"it: motor {mot.force_at(0.0):.6g} <= f (mu - p)/(1 + mu p) = "
                  f"{-f_s * float(L.push_factor(pp, mu)):.6g}")
        status, msg = "stuck", reason
    elif name == "jam":
        stuck = True
        reason = (f"jammed at T = {cT[-1]:.6g}: the contact equations have no solution "
                  f"(friction self-locks the light latch, a Painleve-type paradox)")
        status, msg = "stuck", reason
    elif name == "newton":
        msg = f"the rod's Newton solve failed at T = {cT[-1]:.6g}"
    elif name == "liftoff":
        status = "jumped"
    elif name in ("separation", "edge"):
        unlatch_time, unlatch_reason = float(cT[-1]), name
    elif done >= MAX_ROD_WORK // n and done < n_total:
        msg = (f"the contact phase needed more than {MAX_ROD_WORK // n} rod steps (N = {n}) "
               f"before T = {t_max:g} (a crawling latch; docs/limits.md); stopped at "
               f"T = {cT[-1]:.6g}")
    # ------------------------------------------------------------ free phase
    fT = np.empty(0)
    fser = np.empty((0, 10))
    if name in ("separation", "edge"):
        fs_parts = []
        mu0, mun = state[3], state[4]
        t_end = min(t_max, unlatch_time + FREE_SPAN)
        n_free = min(int(math.ceil((t_end - unlatch_time) / h_rod)), MAX_ROD_WORK // n)
        fdone, fev = 0, 0
        while fdone < n_free:
            k = min(CHUNK, n_free - fdone)
            nd, fev, ser, _, mu0, mun = _rk.integrate(
                x, z, vx, vz, m, ds, kap, Bj, g, Hn, h_rod, np.zeros(k + 1), 0.0, ic, True,
                k, 0, mu0, mun, _NEWTON_TOL, 0)
            fs_parts.append(ser[: nd + 1] if fev else ser[:nd])
            fdone += nd
            if fev:
                break
        else:
            fs_parts.append(ser[nd:nd + 1])
        fser = np.concatenate(fs_parts)
        fser[:, 7] += state[5]  # damping loss continues
        fT = unlatch_time + h_rod * np.arange(fser.shape[0])
        if fev == 1:
            status = "jumped"
        elif fev == -1:
            msg = f"the rod's Newton solve failed at T = {fT[-1]:.6g}"
        else:
            msg = (f"no lift-off within {fT[-1] - unlatch_time:.6g} after unlatching "
                   f"(T = {fT[-1]:.6g}); the rod has no energy-bound proof of none")
    return _assemble(body, latch, K, hold, h_rod, every, cT, cser, fT, fser, state, status,
                     msg, stuck, reason, unlatch_time, unlatch_reason, T_jump, dt)


def _last_row(x, z, vx, vz, m, kap, Bj, ds, g, ic, state, F=math.nan):
    from .rod_kernels import bending_energy_profiled as eb

    r = np.full((1, 16), np.nan)
    r[0, 2] = float(np.dot(m, vz))
    r[0, 3] = float(np.dot(m, z))
    r[0, 4] = float(eb(x, z, kap, Bj, ds))
    r[0, 5] = float(g * np.dot(m, z))
    r[0, 6] = float(0.5 * np.dot(m, vx * vx + vz * vz))
    r[0, 7:9] = state[5:7]
    r[0, 9] = z[ic]
    r[0, 10] = F
    r[0, 11:13] = state[0:2]
    r[0, 13:15] = state[7:9]
    return r


def _assemble(body, latch, K, hold, h, every, cT, cser, fT, fser, state, status, msg, stuck,
              reason, unlatch_time, unlatch_reason, T_jump, dt):
    """Rows of the LatchRun in the shell's units (lengths /K, forces /K, energies /K^2)."""
    from . import latch as L

    geo, mot = latch.geometry, latch.motor
    M = latch.mass
    nc = cT.size
    # centre-of-mass acceleration by central differences of V_com within each phase
    acc_c = np.gradient(cser[:, 2], h) if nc > 1 else np.zeros(nc)
    T = [cT]
    f = [cser[:, 10] / hold]
    X = [cser[:, 11]]
    V = [cser[:, 12]]
    rise = [cser[:, 9]]
    vel = [cser[:, 2]]
    acc = [acc_c]
    Lf = [np.minimum(cser[:, 0], cser[:, 1])]
    led = [np.column_stack([cser[:, 13], cser[:, 14], cser[:, 7], cser[:, 4] + cser[:, 5]
                            + cser[:, 6]])]
    if fT.size:
        # the latch coasts under its motor (Heun's rule at the rod's step; it no longer
        # touches the body) and the motor's work goes on
        Xf = np.empty(fT.size)
        Vf = np.empty(fT.size)
        Wf = np.empty(fT.size)
        Xk, Vk, Wk = state[0], state[1], state[7]
        gain = 0.0 if math.isinf(M) else hold / M
        mscale = mot.speed * K if mot.kind == "linear" else math.inf

        def mf(v):
            if mot.kind == "speed":
                return 0.0
            return mot.force if math.isinf(mscale) else mot.force * max(0.0, 1.0 - v / mscale)

        for i in range(fT.size):
            Xf[i], Vf[i], Wf[i] = Xk, Vk, Wk
            a0 = gain * mf(Vk)
            V1 = Vk + h * a0
            a1 = gain * mf(V1)
            V1 = Vk + 0.5 * h * (a0 + a1)
            X1 = Xk + 0.5 * h * (Vk + V1)
            Wk += 0.5 * h * hold * (mf(Vk) * Vk + mf(V1) * V1)
            Xk, Vk = X1, V1
        acc_f = np.gradient(fser[:, 2], h) if fT.size > 1 else np.zeros(fT.size)
        T.append(fT)
        f.append(np.zeros(fT.size))
        X.append(Xf)
        V.append(Vf)
        rise.append(fser[:, 9])
        vel.append(fser[:, 2])
        acc.append(acc_f)
        Lf.append(np.minimum(fser[:, 0], fser[:, 1]))
        led.append(np.column_stack([Wf, np.full(fT.size, state[8]), fser[:, 7],
                                    fser[:, 4] + fser[:, 5] + fser[:, 6]]))
        # re-contact: the free body caught up with the still-present surface
        if fT.size > 1:
            # checked at every rod step (a brief touch between output samples counts); the
            # gap must first open by RECONTACT_GAP height units: the discrete centre node's
            # grid-scale vibration re-touches a barely leaving surface at the 1e-8 level
            # right after a separation (chatter, not an impact; docs/latch.md)
            yK = K * (geo.height(Xf / K) - float(geo.height(geo.start)))
            gap = yK - fser[:, 9]
            opened = np.cumsum(gap > RECONTACT_GAP * K) > 0
            bad = np.flatnonzero((Xf < K * geo.x_end) & opened & (gap < 0))
            if bad.size and not (status == "jumped" and bad[0] >= fT.size - 1):
                cut = int(bad[0]) + 1
                status = "recontact"
                msg = (f"the body caught up with the latch surface at T = {fT[bad[0]]:.6g} "
                       f"after separating; impacts are not modelled")
                fT, fser = fT[:cut], fser[:cut]
                for lst in (T, f, X, V, rise, vel, acc, Lf, led):
                    lst[-1] = lst[-1][:cut]
    if unlatch_reason == "separation":
        f[0][-1] = max(f[0][-1], 0.0)  # the surface leaves: the force has reached 0
    T, f, X, V = (np.concatenate(a) for a in (T, f, X, V))
    rise, vel, acc, Lf = (np.concatenate(a) for a in (rise, vel, acc, Lf))
    led = np.concatenate(led)
    jumped = status == "jumped"
    fine_T, fine_f = T.copy(), f.copy()
    # subsample: every ``every`` rod steps in each phase, plus each phase's last row
    idx_c = np.unique(np.r_[np.arange(0, nc, every), nc - 1])
    idx = idx_c
    if T.size > nc:
        nf = T.size - nc
        idx = np.r_[idx_c, nc + np.unique(np.r_[np.arange(0, nf, every), nf - 1])]
    vto = math.nan
    if jumped:
        # lift-off between the last two samples (linear interpolation of the reaction,
        # as lamsa.core.rod.nonlinear_jump)
        a, b = Lf[-2], Lf[-1]
        frac = a / (a - b)
        T_jump = float(T[-2] + frac * (T[-1] - T[-2]))
        vto = float(vel[-2] + frac * (vel[-1] - vel[-2]))
        for arr in (f, X, V, rise, acc, Lf):
            arr[-1] = arr[-2] + frac * (arr[-1] - arr[-2])
        vel[-1] = vto
        led[-1] = led[-2] + frac * (led[-1] - led[-2])
        T[-1] = T_jump
        if msg == "":
            lat = "the latch still pressing" if not math.isfinite(unlatch_time) else \
                f"{T_jump - unlatch_time:.6g} after unlatching ({unlatch_reason}) at " \
                f"{unlatch_time:.6g}"
            msg = f"lift-off at T = {T_jump:.10g}, {lat}"
    if status == "undecided" and not msg:
        msg = f"no lift-off and no proof of none up to t_max = {T[-1]:.6g}"
    sel = lambda a: a[idx]  # noqa: E731
    Ts, fs, Xs, Vs = sel(T), sel(f), sel(X) / K, sel(V) / K
    rs, vs, as_, Ls = sel(rise) / K, sel(vel) / K, sel(acc) / K, sel(Lf) / K
    ls = sel(led) / K**2
    if not math.isinf(M):
        KL = 0.5 * M * (sel(V) ** 2) / K**2
    else:
        KL = np.zeros(Ts.size)
    vel_all, acc_all = vel / K, acc / K
    eff = 100.0 * 0.5 * (vto / K) ** 2 / body.stored_energy if jumped else 0.0
    metrics = {
        "takeoff_time": T_jump if jumped else math.nan,
        "takeoff_velocity": vto / K if jumped else math.nan,
        "peak_power": float(np.nanmax(vel_all * acc_all)),
        "peak_kinetic_energy": float(np.nanmax(0.5 * vel_all**2)),
        "peak_acceleration": float(np.nanmax(acc_all)),
        "unlatch_time": unlatch_time,
    }
    ledger = {"motor_work": ls[:, 0], "friction_loss": ls[:, 1], "damping_loss": ls[:, 2],
              "latch_kinetic_energy": KL, "body_energy": ls[:, 3]}
    run = L.LatchRun(status, msg, bool(stuck), reason if stuck else "", jumped,
                     T_jump if jumped else math.nan, vto / K if jumped else math.nan, eff,
                     unlatch_time, unlatch_reason, metrics, Ts, fs, Xs, Vs, rs, vs, as_, Ls,
                     ledger, dt, body.n_modes, (fine_T[:nc + 0], fine_f[:nc + 0], h))
    return run
