"""Compiled kernels of the discrete inextensible rod (beyond the paper).

The rod has ``N`` edges of length ``ds = 1/N`` between ``N + 1`` nodes with lumped
masses (``ds/2`` at the ends, ``ds`` inside).  Positions are Cartesian; the edge
lengths and (in the contact phase) the end heights are holonomic constraints
enforced exactly by RATTLE (Andersen 1983; Leimkuhler & Reich 2004, sec. 7.2).
Bending is the discrete elastica energy ``sum_j (phi_j - kappa ds)^2 / (2 ds)`` with
``phi_j`` the turning angle between edges ``j-1`` and ``j``.  The anisotropic drag
(``H/2`` along, ``H`` across the rod, per unit mass) is treated with the trapezoidal
rule: explicit in the first half kick, implicit in the second.  All constraint
systems are tridiagonal in the ordering ``[contact 0, edge 0 .. edge N-1, contact N]``.

Units: lengths by l, time by (rho h l^4/(E I))^(1/2), forces by E I/l^2,
energies by E I/l.  The derivation is in docs/nonlinear.md.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["integrate", "bending_energy", "bending_forces", "bending_energy_profiled",
           "bending_forces_profiled"]


@njit(cache=True, nogil=True, error_model="numpy")
def _thomas_ws(a, b, c, d, out, cp, dp):
    """Solve a tridiagonal system (sub a, diag b, super c, rhs d) into ``out``, with the
    work arrays ``cp``, ``dp`` (length >= n) supplied: no allocation in a step loop."""
    n = b.shape[0]
    cp[0] = c[0] / b[0]
    dp[0] = d[0] / b[0]
    for i in range(1, n):
        den = b[i] - a[i] * cp[i - 1]
        cp[i] = c[i] / den if i < n - 1 else 0.0
        dp[i] = (d[i] - a[i] * dp[i - 1]) / den
    out[n - 1] = dp[n - 1]
    for i in range(n - 2, -1, -1):
        out[i] = dp[i] - cp[i] * out[i + 1]


@njit(cache=True, nogil=True, error_model="numpy")
def _tridiag_twisted(a, b, c, d, out, cp, dp):
    """Solve a tridiagonal system (sub a, diag b, super c, rhs d) into ``out`` by
    elimination from both ends at once, meeting in the middle row (a "twisted" or
    burn-at-both-ends factorisation; work arrays ``cp``, ``dp`` of length >= n).

    The same pivots as :func:`_thomas_ws` from each end, so as stable for these systems
    (no pivoting in either); the two recurrences are independent, so a core runs them side
    by side: ~1.5x faster than the one-ended sweep at N = 64 (measured), with answers
    equal to it up to rounding.  Beyond the paper (docs/nonlinear.md "Dynamics").
    Hand-written: no library solves small banded systems
    inside a compiled step loop without allocating (scipy's solve_banded is Python-level).
    """
    n = b.shape[0]
    if n < 3:
        _thomas_ws(a, b, c, d, out, cp, dp)
        return
    p = n // 2
    cp[0] = c[0] / b[0]
    dp[0] = d[0] / b[0]
    cp[n - 1] = a[n - 1] / b[n - 1]
    dp[n - 1] = d[n - 1] / b[n - 1]
    for k in range(1, p):
        i = k
        den = b[i] - a[i] * cp[i - 1]
        cp[i] = c[i] / den
        dp[i] = (d[i] - a[i] * dp[i - 1]) / den
        j = n - 1 - k
        if j > p:
            den2 = b[j] - c[j] * cp[j + 1]
            cp[j] = a[j] / den2
            dp[j] = (d[j] - c[j] * dp[j + 1]) / den2
    out[p] = ((d[p] - a[p] * dp[p - 1] - c[p] * dp[p + 1])
              / (b[p] - a[p] * cp[p - 1] - c[p] * cp[p + 1]))
    for k in range(1, p + 1):
        i = p - k
        out[i] = dp[i] - cp[i] * out[i + 1]
        j = p + k
        if j < n:
            out[j] = dp[j] - cp[j] * out[j - 1]


@njit(cache=True, nogil=True, error_model="numpy")
def _thomas(a, b, c, d, out):
    """Solve a tridiagonal system (sub a, diag b, super c, rhs d) into ``out``."""
    n = b.shape[0]
    _thomas_ws(a, b, c, d, out, np.empty(n), np.empty(n))


@njit(cache=True, nogil=True, error_model="numpy")
def _free_end_rows(sa, sb, sc, rhs, n):
    """End rows of the tridiagonal contact system in flight: no end multiplier (identity rows)."""
    sb[0] = 1.0
    sc[0] = 0.0
    rhs[0] = 0.0
    sb[n + 1] = 1.0
    sa[n + 1] = 0.0
    rhs[n + 1] = 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _turn(y, x):
    """atan2(y, x) for the small turning angles of a joint (|y| <= x/8): the Taylor series of
    atan(y/x) to t^17 (truncation < 1e-17 relative, below rounding; measured within 1.01 ulp of
    math.atan2), math.atan2 otherwise.  Beyond the paper (docs/nonlinear.md "Maps over
    (K, tau)").  Hand-written because the libm call cannot be inlined into the force loop:
    ~9 % of a step at N = 64."""
    if x > 0.0 and 8.0 * abs(y) <= x:
        t = y / x
        u = t * t
        p = (1.0 / 17.0)
        p = p * u - 1.0 / 15.0
        p = p * u + 1.0 / 13.0
        p = p * u - 1.0 / 11.0
        p = p * u + 1.0 / 9.0
        p = p * u - 1.0 / 7.0
        p = p * u + 1.0 / 5.0
        p = p * u - 1.0 / 3.0
        return t + t * u * p
    return math.atan2(y, x)


@njit(cache=True, nogil=True, error_model="numpy")
def bending_energy(x, z, kappa, ds):
    """Discrete bending energy sum_j (phi_j - kappa ds)^2/(2 ds) [E I/l]."""
    n = x.shape[0] - 1
    e = 0.0
    for j in range(1, n):
        ax = x[j] - x[j - 1]
        az = z[j] - z[j - 1]
        bx = x[j + 1] - x[j]
        bz = z[j + 1] - z[j]
        phi = math.atan2(ax * bz - az * bx, ax * bx + az * bz)
        e += (phi - kappa * ds) ** 2
    return 0.5 * e / ds


@njit(cache=True, nogil=True, error_model="numpy")
def bending_forces(x, z, kappa, ds, fx, fz):
    """Add minus the gradient of the bending energy to (fx, fz)."""
    n = x.shape[0] - 1
    for j in range(1, n):
        ax = x[j] - x[j - 1]
        az = z[j] - z[j - 1]
        bx = x[j + 1] - x[j]
        bz = z[j + 1] - z[j]
        phi = math.atan2(ax * bz - az * bx, ax * bx + az * bz)
        cj = (phi - kappa * ds) / ds
        a2 = ax * ax + az * az
        b2 = bx * bx + bz * bz
        # d(alpha_b)/d r_{j+1} = (-bz, bx)/|b|^2 ; d(alpha_a)/d r_j = (-az, ax)/|a|^2
        pbx = -bz / b2
        pbz = bx / b2
        pax = -az / a2
        paz = ax / a2
        # phi = alpha_b - alpha_a
        fx[j + 1] -= cj * pbx
        fz[j + 1] -= cj * pbz
        fx[j] -= cj * (-pbx - pax)
        fz[j] -= cj * (-pbz - paz)
        fx[j - 1] -= cj * pax
        fz[j - 1] -= cj * paz


@njit(cache=True, nogil=True, error_model="numpy")
def bending_energy_profiled(x, z, kap, B, ds):
    """sum_j B_j (phi_j - kap_j ds)^2/(2 ds): per-joint stiffness and natural curvature
    (issue 12, docs/profiled.md; arrays of length N+1, entries 1..N-1 used)."""
    n = x.shape[0] - 1
    e = 0.0
    for j in range(1, n):
        ax = x[j] - x[j - 1]
        az = z[j] - z[j - 1]
        bx = x[j + 1] - x[j]
        bz = z[j + 1] - z[j]
        phi = math.atan2(ax * bz - az * bx, ax * bx + az * bz)
        e += B[j] * (phi - kap[j] * ds) ** 2
    return 0.5 * e / ds


@njit(cache=True, nogil=True, error_model="numpy")
def bending_forces_profiled(x, z, kap, B, ds, fx, fz):
    """Add minus the gradient of :func:`bending_energy_profiled` to (fx, fz).

    Each edge's (-e_z, e_x)/|e|^2 is computed once and carried to the next joint (the same
    floating-point operations, in the same order, as computing it at both joints)."""
    n = x.shape[0] - 1
    if n < 2:
        return
    ax = x[1] - x[0]
    az = z[1] - z[0]
    a2 = ax * ax + az * az
    pax = -az / a2
    paz = ax / a2
    for j in range(1, n):
        bx = x[j + 1] - x[j]
        bz = z[j + 1] - z[j]
        phi = _turn(ax * bz - az * bx, ax * bx + az * bz)
        cj = B[j] * (phi - kap[j] * ds) / ds
        b2 = bx * bx + bz * bz
        # d(alpha_b)/d r_{j+1} = (-bz, bx)/|b|^2 ; d(alpha_a)/d r_j = (-az, ax)/|a|^2
        pbx = -bz / b2
        pbz = bx / b2
        # phi = alpha_b - alpha_a
        fx[j + 1] -= cj * pbx
        fz[j + 1] -= cj * pbz
        fx[j] -= cj * (-pbx - pax)
        fz[j] -= cj * (-pbz - paz)
        fx[j - 1] -= cj * pax
        fz[j - 1] -= cj * paz
        ax = bx
        az = bz
        pax = pbx
        paz = pbz


@njit(cache=True, nogil=True, error_model="numpy")
def _forces(x, z, m, kap, B, ds, g, latch, ic, fx, fz):
    n = x.shape[0] - 1
    for j in range(n + 1):
        fx[j] = 0.0
        fz[j] = -m[j] * g
    fz[ic] += latch
    bending_forces_profiled(x, z, kap, B, ds, fx, fz)


@njit(cache=True, nogil=True, error_model="numpy")
def _tangents(x, z, tx, tz):
    n = x.shape[0] - 1
    for j in range(n + 1):
        lo = j - 1 if j > 0 else 0
        hi = j + 1 if j < n else n
        dx = x[hi] - x[lo]
        dz = z[hi] - z[lo]
        r = math.sqrt(dx * dx + dz * dz)
        tx[j] = dx / r
        tz[j] = dz / r


@njit(cache=True, nogil=True, error_model="numpy")
def _drag_power(vx, vz, m, tx, tz, H):
    """Dissipated power sum_j m_j H_j v.(I - t t/2).v [E I/(l t0)] (H_j per node)."""
    p = 0.0
    for j in range(vx.shape[0]):
        vt = vx[j] * tx[j] + vz[j] * tz[j]
        p += m[j] * H[j] * (vx[j] * vx[j] + vz[j] * vz[j] - 0.5 * vt * vt)
    return p


@njit(cache=True, nogil=True, error_model="numpy")
def _kick_system(x, z, tx, tz, w, an_, at_, dt, vhx, vhz, fx, fz, contact, n,
                 cxx, cxz, czz, vx, vz, dxe, dze, sa, sb, sc, rhs):
    """Second half kick of the RATTLE step: the drag-implicit predicted velocities
    (``vx, vz``), the node matrices C_j and the tridiagonal system G C G^T (``sa, sb, sc``,
    ``rhs``) of the velocity constraints (edge lengths; the two floor contacts when
    ``contact``).  Shared by the free/contact rod (``integrate``) and the latched rod
    (``lamsa.core.latch_rod``), which borders this system with its centre row.
    Beyond the paper; derivation in docs/nonlinear.md."""
    for j in range(n + 1):
        an = an_[j]
        at = at_[j]
        s = 0.5 * dt * w[j]
        cxx[j] = s * (an + (at - an) * tx[j] * tx[j])
        cxz[j] = s * (at - an) * tx[j] * tz[j]
        czz[j] = s * (an + (at - an) * tz[j] * tz[j])
        ux = vhx[j] + 0.5 * dt * w[j] * fx[j]
        uz = vhz[j] + 0.5 * dt * w[j] * fz[j]
        # vt~ = A^{-1} u  (stored in vx, vz)
        ut = ux * tx[j] + uz * tz[j]
        vx[j] = an * ux + (at - an) * ut * tx[j]
        vz[j] = an * uz + (at - an) * ut * tz[j]
    for i in range(n):
        dxe[i] = x[i + 1] - x[i]
        dze[i] = z[i + 1] - z[i]
    for i in range(n):
        k = i + 1
        dx_ = dxe[i]
        dz_ = dze[i]
        # d.C_j.d' helper inline
        cl = dx_ * (cxx[i] * dx_ + cxz[i] * dz_) + dz_ * (cxz[i] * dx_ + czz[i] * dz_)
        cr = dx_ * (cxx[i + 1] * dx_ + cxz[i + 1] * dz_) + dz_ * (cxz[i + 1] * dx_ + czz[i + 1] * dz_)
        sb[k] = -(cl + cr)
        if i < n - 1:
            ex = dxe[i + 1]
            ez = dze[i + 1]
            sc[k] = dx_ * (cxx[i + 1] * ex + cxz[i + 1] * ez) + dz_ * (cxz[i + 1] * ex + czz[i + 1] * ez)
        else:
            sc[k] = -(dx_ * cxz[n] + dz_ * czz[n]) if contact else 0.0
        if i > 0:
            ex = dxe[i - 1]
            ez = dze[i - 1]
            sa[k] = dx_ * (cxx[i] * ex + cxz[i] * ez) + dz_ * (cxz[i] * ex + czz[i] * ez)
        else:
            sa[k] = (dx_ * cxz[0] + dz_ * czz[0]) if contact else 0.0
        rhs[k] = -(dx_ * (vx[i + 1] - vx[i]) + dz_ * (vz[i + 1] - vz[i]))
    if contact:
        sb[0] = -czz[0]
        sc[0] = cxz[0] * dxe[0] + czz[0] * dze[0]
        rhs[0] = -vz[0]
        sb[n + 1] = -czz[n]
        sa[n + 1] = -(cxz[n] * dxe[n - 1] + czz[n] * dze[n - 1])
        rhs[n + 1] = -vz[n]
    else:
        _free_end_rows(sa, sb, sc, rhs, n)
    sa[0] = 0.0
    sc[n + 1] = 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def integrate(x, z, vx, vz, m, ds, kappa, B, g, H, dt, fvals, latch0, ic, contact,
              n_max, stop, mu0_prev, mun_prev, newton_tol, frame_every, ledger=True, step0=0,
              lam_hist=None):
    """Advance the rod with RATTLE until a stop event or ``n_max`` steps.

    Parameters
    ----------
    x, z, vx, vz : ndarray (N+1,)
        Node positions and velocities, updated in place (the state at the last
        accepted time).
    m : ndarray (N+1,)
        Lumped masses.
    kappa : ndarray (N+1,)
        Natural curvature at the joints (signed, -K c(X_j) for the arch) [1/l].
    B : ndarray (N+1,)
        Bending stiffness at the joints (t^3 of the profile; 1 for a uniform strip) [E I].
    H : ndarray (N+1,)
        Drag rate per unit mass at each node (H for a uniform strip; H L_j/m_j, L_j the
        lumped length, for a profiled one: the drag per unit length stays uniform).
    g : float
        Weight per unit mass (K/beta in rod units).
    fvals : ndarray (n_max+1,)
        Release protocol f(t_n), multiplying ``latch0`` (the latch force on node
        ``ic``; zero it to switch the latch off).
    contact : bool
        Whether both ends are held on the floor (bilateral during the step; the
        sign of the reaction is monitored).
    stop : int
        0: stop when an end reaction becomes negative (lift-off); 1: stop when the
        vertical velocity of the centre of mass becomes <= 0 (apex); 2: never.
    mu0_prev, mun_prev : float
        Velocity multipliers of the two contacts at the initial time (for the
        symmetric reaction estimate), nan if unknown.
    ledger : bool
        Compute the energy ledger (series columns 4-8: E_bend, E_grav, E_kin, E_diss,
        W_latch); False leaves them NaN and skips that work (~10-20 % of a step; the
        motion, reactions, V_com and z_com are bit-identical either way).
    step0 : int
        Index of the first step in a run continued in pieces (the state, ``fvals`` and
        ``mu0_prev``/``mun_prev`` those of step ``step0``): the stop events are tested from
        global step 1 on, so pieces reproduce one long run exactly.
    lam_hist : ndarray (2 N + 5,), optional
        The predictor's history of the position multipliers, updated in place: [count,
        lambda of the last step (N + 2), of the step before (N + 2)].  Pass the same array
        to every piece of a run continued in pieces (zeros at the start); None: a fresh
        history.  The Newton solve for the multipliers of each step starts from the linear
        extrapolation 2 lambda_{n-1} - lambda_{n-2} (lambda_{n-1} on the second step, 0 on
        the first): one tridiagonal solve per step instead of two (docs/nonlinear.md).
        A count of -1 switches the predictor off (every step from 0, as before issue 20;
        the tests compare the two).

    Returns
    -------
    n_done : int
        Number of accepted steps; the state arrays hold time n_done*dt.
    event : int
        1 if the stop event was met at step n_done (the sample n_done is the first
        one past the event), 0 otherwise, -1 if a Newton solve failed.
    series : ndarray (n_max+1, 10)
        Per accepted time: R0, RN, Vcom, zcom, Ebend, Egrav, Ekin, Ediss, Wlatch, zc.
    frames : ndarray (n_frames, 2, N+1)
        Node positions every ``frame_every`` steps (empty if ``frame_every`` is 0).
    """
    n = x.shape[0] - 1
    nc = n + 2
    w = 1.0 / m
    h = 0.5 * dt * dt
    series = np.full((n_max + 1, 10), np.nan)
    if frame_every > 0:
        frames = np.empty((n_max // frame_every + 1, 2, n + 1))
    else:
        frames = np.empty((0, 2, n + 1))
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
    if lam_hist is None:
        hist = np.zeros(2 * nc + 1)
    else:
        hist = lam_hist
    dl = np.empty(nc)
    sa = np.empty(nc)
    sb = np.empty(nc)
    sc = np.empty(nc)
    rhs = np.empty(nc)
    cpw = np.empty(nc)  # work arrays of the tridiagonal solves
    dpw = np.empty(nc)
    vhx = np.empty(n + 1)
    vhz = np.empty(n + 1)
    # C_j = (dt/2) w_j A_j^{-1}, A_j^{-1} = an I + (at - an) t t^T
    cxx = np.empty(n + 1)
    cxz = np.empty(n + 1)
    czz = np.empty(n + 1)
    # implicit-drag factors of the second half kick (constant: H and dt do not change)
    an_ = np.empty(n + 1)
    at_ = np.empty(n + 1)
    for j in range(n + 1):
        an_[j] = 1.0 / (1.0 + 0.5 * dt * H[j])
        at_[j] = 1.0 / (1.0 + 0.25 * dt * H[j])

    _forces(x, z, m, kappa, B, ds, g, latch0 * fvals[0], ic, fx, fz)
    _tangents(x, z, tx, tz)
    ediss = 0.0
    wlatch = 0.0
    pdrag = _drag_power(vx, vz, m, tx, tz, H) if ledger else 0.0
    mu0 = mu0_prev
    mun = mun_prev
    n_frame = 0
    event = 0
    step = 0
    while True:
        # ---- energies and observables at time step*dt
        vcom = 0.0
        zcom = 0.0
        for j in range(n + 1):
            vcom += m[j] * vz[j]
            zcom += m[j] * z[j]
        series[step, 2] = vcom
        series[step, 3] = zcom
        if ledger:
            ek = 0.0
            eg = 0.0
            for j in range(n + 1):
                ek += 0.5 * m[j] * (vx[j] * vx[j] + vz[j] * vz[j])
                eg += m[j] * g * z[j]
            series[step, 4] = bending_energy_profiled(x, z, kappa, B, ds)
            series[step, 5] = eg
            series[step, 6] = ek
            series[step, 7] = ediss
            series[step, 8] = wlatch
        series[step, 9] = z[ic]
        if frame_every > 0 and step % frame_every == 0:
            for j in range(n + 1):
                frames[n_frame, 0, j] = x[j]
                frames[n_frame, 1, j] = z[j]
            n_frame += 1
        if stop == 1 and step + step0 > 0 and vcom <= 0.0:
            event = 1
            break
        if step >= n_max:
            break
        # ---- first half kick + drift (unconstrained), explicit drag
        for j in range(n + 1):
            vt = vx[j] * tx[j] + vz[j] * tz[j]
            adx = -H[j] * (vx[j] - 0.5 * vt * tx[j])
            adz = -H[j] * (vz[j] - 0.5 * vt * tz[j])
            xs[j] = x[j] + dt * vx[j] + h * (w[j] * fx[j] + adx)
            zs[j] = z[j] + dt * vz[j] + h * (w[j] * fz[j] + adz)
        for i in range(n):
            dxe[i] = x[i + 1] - x[i]
            dze[i] = z[i + 1] - z[i]
        # ---- Newton for the position multipliers, from the predictor (a retry from 0 if
        # that fails to converge)
        count = hist[0]
        for k in range(nc):
            if count >= 2.0:
                lam[k] = 2.0 * hist[1 + k] - hist[1 + nc + k]
            elif count >= 1.0:
                lam[k] = hist[1 + k]
            else:
                lam[k] = 0.0
        ok = False
        dd = ds * ds
        for _it in range(100):
            if _it == 50:  # the predictor failed: restart from lam = 0
                if count <= 0.0:
                    break
                count = 0.0
                for k in range(nc):
                    lam[k] = 0.0
            # positions from lam (lam = 0: the positions are xs exactly)
            if (_it == 0 or _it == 50) and count <= 0.0:
                for j in range(n + 1):
                    xn[j] = xs[j]
                    zn[j] = zs[j]
            else:
                # the end nodes apart (one edge, the contact), the inner ones branch-free;
                # the same operations in the same order as one loop with the branches
                gx = 0.0 - 2.0 * lam[1] * dxe[0]
                gz = 0.0 - 2.0 * lam[1] * dze[0]
                if contact:
                    gz += lam[0]
                xn[0] = xs[0] - h * w[0] * gx
                zn[0] = zs[0] - h * w[0] * gz
                for j in range(1, n):
                    gx = 0.0 + 2.0 * lam[j] * dxe[j - 1]  # edge j-1 has index j in lam
                    gz = 0.0 + 2.0 * lam[j] * dze[j - 1]
                    gx -= 2.0 * lam[j + 1] * dxe[j]
                    gz -= 2.0 * lam[j + 1] * dze[j]
                    xn[j] = xs[j] - h * w[j] * gx
                    zn[j] = zs[j] - h * w[j] * gz
                gx = 0.0 + 2.0 * lam[n] * dxe[n - 1]
                gz = 0.0 + 2.0 * lam[n] * dze[n - 1]
                if contact:
                    gz += lam[n + 1]
                xn[n] = xs[n] - h * w[n] * gx
                zn[n] = zs[n] - h * w[n] * gz
            # residual first: the converged pass (one of ~2 per step) needs no matrix;
            # max |g_i|/ds^2 = (max |g_i|)/ds^2 exactly (rounding is monotone)
            gmax = 0.0
            for i in range(n):
                Dx = xn[i + 1] - xn[i]
                Dz = zn[i + 1] - zn[i]
                gi = Dx * Dx + Dz * Dz - dd
                gmax = max(gmax, abs(gi))
                rhs[i + 1] = -gi
            res = gmax / dd
            if contact:
                res = max(res, max(abs(zn[0]), abs(zn[n])) / ds)
            if res < newton_tol:
                ok = True
                break
            c4 = 4.0 * h
            for i in range(n):
                Dx = xn[i + 1] - xn[i]
                Dz = zn[i + 1] - zn[i]
                k = i + 1
                sb[k] = -c4 * (w[i] + w[i + 1]) * (Dx * dxe[i] + Dz * dze[i])
                if i < n - 1:
                    sc[k] = c4 * w[i + 1] * (Dx * dxe[i + 1] + Dz * dze[i + 1])
                if i > 0:
                    sa[k] = c4 * w[i] * (Dx * dxe[i - 1] + Dz * dze[i - 1])
            Dz0 = zn[1] - zn[0]
            DzN = zn[n] - zn[n - 1]
            sa[1] = 2.0 * h * w[0] * Dz0 if contact else 0.0
            sc[n] = -2.0 * h * w[n] * DzN if contact else 0.0
            if contact:
                rhs[0] = -zn[0]
                sb[0] = -h * w[0]
                sc[0] = 2.0 * h * w[0] * dze[0]
                rhs[n + 1] = -zn[n]
                sb[n + 1] = -h * w[n]
                sa[n + 1] = -2.0 * h * w[n] * dze[n - 1]
            else:
                _free_end_rows(sa, sb, sc, rhs, n)
            sa[0] = 0.0
            sc[n + 1] = 0.0
            _tridiag_twisted(sa, sb, sc, rhs, dl, cpw, dpw)
            for k in range(nc):
                lam[k] += dl[k]
        if not ok:
            event = -1
            break
        for k in range(nc):
            hist[1 + nc + k] = hist[1 + k]
            hist[1 + k] = lam[k]
        if hist[0] >= 0.0:
            hist[0] = min(hist[0] + 1.0, 2.0)
        # ---- reaction at time step*dt (average of the two RATTLE multipliers)
        if contact:
            if math.isnan(mu0):
                r0 = -lam[0]
                rn = -lam[n + 1]
            else:
                r0 = -0.5 * (lam[0] + mu0)
                rn = -0.5 * (lam[n + 1] + mun)
            series[step, 0] = r0
            series[step, 1] = rn
            if stop == 0 and step + step0 > 0 and min(r0, rn) < 0.0:
                event = 1
                break
        # ---- accept positions, half-step velocities
        zc_old = z[ic]
        f_old = latch0 * fvals[step]
        for j in range(n + 1):
            vhx[j] = (xn[j] - x[j]) / dt
            vhz[j] = (zn[j] - z[j]) / dt
            x[j] = xn[j]
            z[j] = zn[j]
        f_new = latch0 * fvals[step + 1]
        wlatch += 0.5 * (f_old + f_new) * (z[ic] - zc_old)
        _forces(x, z, m, kappa, B, ds, g, f_new, ic, fx, fz)
        _tangents(x, z, tx, tz)
        # ---- second half kick: implicit drag, velocity constraints
        _kick_system(x, z, tx, tz, w, an_, at_, dt, vhx, vhz, fx, fz, contact, n,
                     cxx, cxz, czz, vx, vz, dxe, dze, sa, sb, sc, rhs)
        _tridiag_twisted(sa, sb, sc, rhs, dl, cpw, dpw)
        # v = vt~ - C G^T mu
        # (end nodes apart, as for the positions)
        gx = 0.0 - dl[1] * dxe[0]
        gz = 0.0 - dl[1] * dze[0]
        if contact:
            gz += dl[0]
        vx[0] -= cxx[0] * gx + cxz[0] * gz
        vz[0] -= cxz[0] * gx + czz[0] * gz
        for j in range(1, n):
            gx = 0.0 + dl[j] * dxe[j - 1]
            gz = 0.0 + dl[j] * dze[j - 1]
            gx -= dl[j + 1] * dxe[j]
            gz -= dl[j + 1] * dze[j]
            vx[j] -= cxx[j] * gx + cxz[j] * gz
            vz[j] -= cxz[j] * gx + czz[j] * gz
        gx = 0.0 + dl[n] * dxe[n - 1]
        gz = 0.0 + dl[n] * dze[n - 1]
        if contact:
            gz += dl[n + 1]
        vx[n] -= cxx[n] * gx + cxz[n] * gz
        vz[n] -= cxz[n] * gx + czz[n] * gz
        if contact:
            mu0 = dl[0]
            mun = dl[n + 1]
        if ledger:
            pnew = _drag_power(vx, vz, m, tx, tz, H)
            ediss += 0.5 * dt * (pdrag + pnew)
            pdrag = pnew
        step += 1
    return step, event, series, frames[:n_frame], mu0, mun
