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


def massspring_data(tau, betas=MASSSPRING_BETAS, gamma=0.1, mu=0.1):
    """{(protocol, beta): (T_jump, velocity)} over ``tau`` (SI "Jumping efficiency")."""
    from lamsa.core.massspring import MassSpringParams, jump
    from lamsa.core.release import get_protocol

    out = {}
    for name in PROTOCOLS:
        for beta in betas:
            p = MassSpringParams(beta, gamma, mu)
            rs = [jump(p, get_protocol(name, t)) for t in tau]
            out[(name, beta)] = (np.array([r.T_jump for r in rs]),
                                 np.array([r.velocity for r in rs]))
    return out


def shell_efficiency_data(n_tau: int, betas=SHELL_BETAS, H=SHELL_H, rtol=1e-6, modes=None):
    """({beta: tau}, {(protocol, beta): efficiency [%]}) for the linear shell (beyond the paper)."""
    from lamsa.core.shell.protocols import jump_protocol

    taus, eff = {}, {}
    for beta in betas:
        t = np.geomspace(0.005, 0.8 * max(beta, 1.0), n_tau)
        taus[beta] = t
        for name in PROTOCOLS:
            rs = [jump_protocol(beta, x, H, name, rtol=rtol,
                                modes=modes if modes is not None else "converged") for x in t]
            eff[(name, beta)] = np.array([r.efficiency_percent if r.jumped else np.nan
                                          for r in rs])
    return taus, eff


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


@register("si_massspring", "SI Fig. 1Dmassspring")
def si_massspring(outdir: Path, quick: bool) -> list[Path]:
    """T_jump and jump velocity vs tau, beta = 2.3, 5, 10, Gamma = 0.1, mu = 0.1."""
    from lamsa.plotting.protocols import plot_massspring

    tau = np.geomspace(0.01, 10, 24 if quick else 160)
    data = massspring_data(tau)
    fig, _ = plot_massspring(tau, data, MASSSPRING_BETAS)
    path = Path(outdir) / "si_massspring.png"
    fig.savefig(path, dpi=130)
    return [path]


@register("shell_protocol_efficiency", "beyond the paper (main-text Fig. 4, three protocols)")
def shell_protocol_efficiency(outdir: Path, quick: bool) -> list[Path]:
    """Efficiency of the linear shell vs tau for the three protocols, beta = 1, 10, H = 0.1."""
    from lamsa.plotting.protocols import plot_shell_protocol_efficiency

    if quick:
        taus, eff = shell_efficiency_data(6, modes=101)
    else:
        taus, eff = shell_efficiency_data(48)
    fig, _ = plot_shell_protocol_efficiency(taus, eff, SHELL_BETAS, SHELL_H, TAU_EFF_FACTOR)
    path = Path(outdir) / "shell_protocol_efficiency.png"
    fig.savefig(path, dpi=130)
    return [path]
