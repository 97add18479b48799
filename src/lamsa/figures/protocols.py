"""Figures of the release protocols, the 1D mass-spring model and the shell per protocol.

``si_release_protocols`` (SI Fig. 1Dforces), ``si_massspring`` (SI Fig. 1Dmassspring) and,
beyond the paper, ``shell_protocol_efficiency`` (main-text Fig. 4 for three protocols).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import register

PROTOCOLS = ("exponential", "linear", "cosine")
MASSSPRING_BETAS = (2.3, 5.0, 10.0)
SHELL_BETAS = (1.0, 10.0)
SHELL_H = 0.1
TAU_EFF_FACTOR = {"exponential": 1.0, "linear": 0.5, "cosine": 2.0 / math.pi}


def massspring_curve(name: str, beta: float, tau, gamma: float = 0.1, mu: float = 0.1):
    """(T_jump, velocity) of the mass-spring over ``tau`` for one protocol and beta."""
    from lamsa.core.massspring import MassSpringParams, jump
    from lamsa.core.release import get_protocol

    p = MassSpringParams(beta, gamma, mu)
    rs = [jump(p, get_protocol(name, t)) for t in tau]
    return (np.array([r.T_jump for r in rs]), np.array([r.velocity for r in rs]))


def massspring_data(tau, betas=MASSSPRING_BETAS, gamma=0.1, mu=0.1):
    """{(protocol, beta): (T_jump, velocity)} over ``tau`` (SI "Jumping efficiency"); each
    curve one :func:`massspring_curve` call (shared: a job of ``lamsa reproduce``)."""
    from . import shared

    return {(name, beta): shared(massspring_curve, name, beta, tau, gamma, mu)
            for name in PROTOCOLS for beta in betas}


def _massspring_tau(quick: bool):
    return np.geomspace(0.01, 10, 24 if quick else 160)


def _massspring_jobs(quick: bool):
    from . import Job

    tau = _massspring_tau(quick)
    # ~0.01-0.1 s a point; beta = 2.3 (slow take-offs) the dearest
    return [Job(massspring_curve, (name, beta, tau, 0.1, 0.1), cost=0.05 * tau.size)
            for name in PROTOCOLS for beta in MASSSPRING_BETAS]


def shell_efficiency_curve(beta: float, name: str, tau, H: float, rtol: float, modes):
    """Efficiency [%] of the linear shell over ``tau`` for one protocol (nan: no jump)."""
    from lamsa.core.shell.protocols import jump_protocol

    rs = [jump_protocol(beta, x, H, name, rtol=rtol,
                        modes=modes if modes is not None else "converged") for x in tau]
    return np.array([r.efficiency_percent if r.jumped else np.nan for r in rs])


def _shell_tau(beta: float, n_tau: int):
    return np.geomspace(0.005, 0.8 * max(beta, 1.0), n_tau)


def shell_efficiency_data(n_tau: int, betas=SHELL_BETAS, H=SHELL_H, rtol=1e-6, modes=None):
    """({beta: tau}, {(protocol, beta): efficiency [%]}) for the linear shell (beyond the
    paper); each curve one :func:`shell_efficiency_curve` call (shared: a job of
    ``lamsa reproduce``)."""
    from . import shared

    taus, eff = {}, {}
    for beta in betas:
        t = _shell_tau(beta, n_tau)
        taus[beta] = t
        for name in PROTOCOLS:
            eff[(name, beta)] = shared(shell_efficiency_curve, beta, name, t, H, rtol, modes)
    return taus, eff


def _shell_settings(quick: bool):
    return (6, 101) if quick else (48, None)


def _shell_jobs(quick: bool):
    from . import Job

    n_tau, modes = _shell_settings(quick)
    # ~0.3 s a point (converged modes)
    return [Job(shell_efficiency_curve, (beta, name, _shell_tau(beta, n_tau), SHELL_H, 1e-6,
                                         modes), cost=0.3 * n_tau)
            for beta in SHELL_BETAS for name in PROTOCOLS]


@register("si_release_protocols", "SI Fig. 1Dforces (eq:relaxation)")
def si_release_protocols(outdir: Path, quick: bool) -> list[Path]:
    """F(T)/F0 of the exponential, linear and cosine release for several tau."""
    from lamsa.core.release import get_protocol
    from lamsa.plotting.protocols import plot_release_protocols

    T = np.linspace(0, 4, 401)
    curves = {(n, t): get_protocol(n, t).value(T) for n in PROTOCOLS for t in (0.5, 1.0, 2.0)}
    fig, _ = plot_release_protocols(T, curves)
    path = Path(outdir) / "si_release_protocols.png"
    fig.savefig(path, dpi=130)
    return [path]


@register("si_massspring", "SI Fig. 1Dmassspring", jobs=_massspring_jobs)
def si_massspring(outdir: Path, quick: bool) -> list[Path]:
    """T_jump and jump velocity vs tau, beta = 2.3, 5, 10, Gamma = 0.1, mu = 0.1."""
    from lamsa.plotting.protocols import plot_massspring

    tau = _massspring_tau(quick)
    data = massspring_data(tau)
    fig, _ = plot_massspring(tau, data, MASSSPRING_BETAS)
    path = Path(outdir) / "si_massspring.png"
    fig.savefig(path, dpi=130)
    return [path]


@register("shell_protocol_efficiency", "beyond the paper (main-text Fig. 4, three protocols)",
          jobs=_shell_jobs)
def shell_protocol_efficiency(outdir: Path, quick: bool) -> list[Path]:
    """Efficiency of the linear shell vs tau for the three protocols, beta = 1, 10, H = 0.1."""
    from lamsa.plotting.protocols import plot_shell_protocol_efficiency

    n_tau, modes = _shell_settings(quick)
    taus, eff = shell_efficiency_data(n_tau, modes=modes)
    fig, _ = plot_shell_protocol_efficiency(taus, eff, SHELL_BETAS, SHELL_H, TAU_EFF_FACTOR)
    path = Path(outdir) / "shell_protocol_efficiency.png"
    fig.savefig(path, dpi=130)
    return [path]
