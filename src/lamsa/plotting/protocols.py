"""Plots of release protocols, the 1D mass-spring model and the shell's efficiency per
protocol (matplotlib only; takes computed arrays, returns (fig, ax))."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_release_protocols", "plot_massspring", "plot_shell_protocol_efficiency",
           "PROTOCOL_STYLE"]

PROTOCOL_STYLE = {
    "exponential": dict(color="#1f77b4", marker="o"),
    "linear": dict(color="#d62728", marker="s"),
    "cosine": dict(color="#2ca02c", marker="^"),
}


def plot_release_protocols(T, curves):
    """SI Fig. 1Dforces: F(T)/F0 for each protocol and tau.

    Parameters
    ----------
    T : ndarray
        Times [-].
    curves : dict
        {(protocol name, tau): F/F0 array}.
    """
    names = list(dict.fromkeys(k[0] for k in curves))
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.4), sharey=True,
                             constrained_layout=True)
    axes = np.atleast_1d(axes)
    taus = sorted({k[1] for k in curves})
    shades = plt.cm.viridis(np.linspace(0.1, 0.85, len(taus)))
    for ax, name in zip(axes, names):
        for tau, col in zip(taus, shades):
            if (name, tau) in curves:
                ax.plot(T, curves[(name, tau)], color=col, lw=2, label=rf"$\tau={tau:g}$")
        ax.set_title(name)
        ax.set_xlabel(r"$T$")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(r"$F(T)/F_0$")
    axes[-1].legend(frameon=False)
    fig.suptitle(r"Latch-release protocols $F(T)/F_0$ with release time $\tau$ "
                 "(SI, analytical expressions)")
    return fig, axes


def plot_massspring(tau, results, betas):
    """SI Fig. 1Dmassspring: (A) T_jump and (B) jump velocity vs tau.

    Parameters
    ----------
    tau : ndarray
        Release time scales [-].
    results : dict
        {(protocol, beta): (T_jump array, velocity array)}, NaN where no jump.
    betas : sequence of float
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    styles = ["-", "--", ":"]
    for (name, beta), (tj, v) in results.items():
        st = PROTOCOL_STYLE[name]
        ls = styles[list(betas).index(beta) % 3]
        lab = rf"{name}, $\beta={beta:g}$"
        a.plot(tau, tj, ls=ls, color=st["color"], lw=1.8, label=lab)
        b.plot(tau, v, ls=ls, color=st["color"], lw=1.8, label=lab)
    for ax, yl, lab in ((a, r"$T_{\rm jump}$", "A"), (b, r"$\dot Z_1(T_{\rm jump})$", "B")):
        ax.set_xscale("log")
        ax.set_xlabel(r"release time $\tau$")
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3, which="both")
        ax.set_title(lab, loc="left", fontweight="bold")
    b.legend(frameon=False, fontsize=8, ncol=1)
    fig.suptitle(r"1D mass-spring LaMSA model ($\Gamma=0.1$, $\mu=0.1$)")
    return fig, (a, b)


def plot_shell_protocol_efficiency(tau, eff, betas, H, tau_eff_factor):
    """Shell efficiency vs tau per protocol (beyond the paper; cf. main-text Fig. 4).

    Parameters
    ----------
    tau : dict
        {beta: tau array} [-].
    eff : dict
        {(protocol, beta): efficiency array [%]} (NaN where no jump).
    betas : sequence of float
    H : float
    tau_eff_factor : dict
        {protocol: int_0^inf f dT / tau} (1, 1/2, 2/pi) for the right panel.
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.3), constrained_layout=True)
    styles = ["-", "--", ":"]
    for (name, beta), e in eff.items():
        st = PROTOCOL_STYLE[name]
        ls = styles[list(betas).index(beta) % 3]
        t = tau[beta]
        lab = rf"{name}, $\beta={beta:g}$"
        a.plot(t, e, ls=ls, color=st["color"], lw=1.8, label=lab)
        b.plot(t * tau_eff_factor[name], e, ls=ls, color=st["color"], lw=1.8, label=lab)
    a.set_xlabel(r"release time scale $\tau$")
    b.set_xlabel(r"mean release time $\int_0^\infty F\,dT/F_0$")
    for ax, lab in ((a, "A"), (b, "B")):
        ax.set_xscale("log")  # tau is log-spaced
        ax.set_yscale("log")
        ax.set_ylim(1e-2, 100)
        ax.set_ylabel(r"efficiency $\mathcal{E}$ [%]")
        ax.grid(alpha=0.3, which="both")
        ax.set_title(lab, loc="left", fontweight="bold")
    a.legend(frameon=False, fontsize=8)
    fig.suptitle(rf"Linear shell: jumping efficiency for three release protocols ($H={H:g}$)")
    return fig, (a, b)
