"""Fig. 3 (latch force vs natural curvature) and the SI stored-energy figure.

Larva geometry of :func:`lamsa.cases.larva` (square h x h section, the assumption that
reproduces the printed 0.2 mN); E = 10, 9.25 and 14.9 kPa.  Linear theory: SI
eq:discont_3rd_deriv and eq:stored_energy; non-linear: :mod:`lamsa.core.elastica` with
gravity at the shell's fixed gravity parameter G = K/beta.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from lamsa.cases import LARVA_KAPPA0, LARVA_MODULI, larva
from lamsa.core.elastica import latched_state, states_at_fixed_gravity
from lamsa.core.shell.statics import latch_force, stored_energy
from lamsa.figures import register

_LABELS = {10e3: r"$E = 10$ kPa", 9.25e3: r"$E = 9.25$ kPa", 14.9e3: r"$E = 14.9$ kPa"}
BETA_FLAT = 5.0 / 48.0  # SI eq:cond_betacrit: F0(beta) = 0 (latch_force changes sign)


def _kappa(quick: bool) -> np.ndarray:
    """The natural curvatures |kappa0| [1/m] of the curves."""
    # quick mode spans the same kappa0 range as the full figure (the sign change of the
    # linear force at small kappa0 shows in both), only coarser
    return (np.linspace(0.05, 2.2, 12) if quick else np.linspace(0.05, 2.2, 60)) * 1e3


def _curve(E: float, kappa: np.ndarray) -> dict:
    """Dimensional force [mN] and energy [uJ] vs kappa0 [1/mm] for the modulus E [Pa] at
    the curvatures ``kappa`` [1/m]."""
    c = larva(modulus=E)
    r = c.results
    K_max = r["curvature_length"]
    beta_max = r["beta"]
    gravity = K_max / beta_max  # fixed for a given shell
    f_scale = r["max_latch_force_linear_mN"] / -latch_force(beta_max)  # [mN] per F at k_max
    e_scale = r["stored_energy_linear_uJ"] / stored_energy(beta_max)
    K = kappa / LARVA_KAPPA0 * K_max
    beta = K / gravity
    # scales: force ~ kappa0, energy ~ kappa0^2
    fs = f_scale * kappa / LARVA_KAPPA0
    es = e_scale * (kappa / LARVA_KAPPA0) ** 2
    lin_F = -np.array([latch_force(b) for b in beta]) * fs
    lin_E = np.array([stored_energy(b) for b in beta]) * es
    sts = states_at_fixed_gravity(gravity, K, n_points=51)
    nl_F = np.array([s.pressing_force if s.exists else np.nan for s in sts]) * fs
    nl_E = np.array([s.stored_energy if s.exists else np.nan for s in sts]) * es
    # SI eq:cond_betacrit: below beta = 5/48 the linear F0 changes sign (the weight
    # alone presses the centre onto the floor; the latch would have to pull)
    kappa_flat = BETA_FLAT * gravity / K_max * LARVA_KAPPA0 * 1e-3  # [1/mm]
    return dict(E=E, label=_LABELS.get(E, f"E = {E / 1e3:g} kPa"), kappa=kappa * 1e-3,
                linF=lin_F, nlF=nl_F, linE=lin_E, nlE=nl_E, r=r, kappa_flat=kappa_flat)


@lru_cache(maxsize=2)
def _curves(quick: bool):
    """:func:`_curve` for the three moduli (Fig. 3 and the SI stored-energy figure share
    them: computed once per ``lamsa reproduce`` run, where each is a job)."""
    from lamsa.figures import shared

    kappa = _kappa(quick)
    return [shared(_curve, float(E), kappa) for E in LARVA_MODULI.values()]


def _curve_jobs(quick: bool):
    from lamsa.figures import Job

    # ~25-50 s of CPU a modulus (60 non-linear latched states), quick ~1/5 of it
    kappa = _kappa(quick)
    return [Job(_curve, (float(E), kappa), cost=8.0 if quick else 40.0)
            for E in LARVA_MODULI.values()]


@register("fig3_latch_force", "main text Fig. 3", jobs=_curve_jobs)
def fig3_latch_force(outdir: Path, quick: bool) -> list[Path]:
    """Latch force of the fully indented larva vs natural curvature, linear and non-linear."""
    import matplotlib.pyplot as plt

    from lamsa.plotting.elastica import plot_curves_vs_curvature

    cs = _curves(quick)
    curves = [dict(label=c["label"], kappa=c["kappa"], linear=c["linF"], nonlinear=c["nlF"])
              for c in cs]
    k_flat = max(c["kappa_flat"] for c in cs)
    fig, ax = plot_curves_vs_curvature(
        curves, ylabel=r"latch force $f_0$ [mN]",
        title=r"Latch force of the fully indented shell, $L.\ biguttatus$ geometry",
        vlines=[(LARVA_KAPPA0 * 1e-3,
                 rf"$L.\ biguttatus$: $|\kappa_0| = {LARVA_KAPPA0 * 1e-3:.3g}$ mm$^{{-1}}$")],
        negative_below=(k_flat, r"$\beta < 5/48$: weight alone flattens the shell,"
                                "\n" r"linear $f_0 < 0$ (the latch would pull)"))
    path = Path(outdir) / "fig3_latch_force.png"
    fig.savefig(path, dpi=100 if quick else 200)
    plt.close(fig)
    return [path]


@register("si_stored_energy", "SI Fig. (stored energy, Larval Beetles)", jobs=_curve_jobs)
def si_stored_energy(outdir: Path, quick: bool) -> list[Path]:
    """Stored (bending + gravitational) energy vs natural curvature; grey symbols: one pair
    of legs (kappa0_max/3) and dashed lines: the energy at kappa0_max."""
    import matplotlib.pyplot as plt

    from lamsa.plotting.elastica import plot_curves_vs_curvature

    cs = _curves(quick)
    curves = [dict(label=c["label"], kappa=c["kappa"], linear=c["linE"], nonlinear=c["nlE"])
              for c in cs]
    markers = [dict(x=[LARVA_KAPPA0 * 1e-3 / 3],
                    y=[c["r"]["stored_energy_per_pair_linear_uJ"]], marker=m,
                    label=f"one pair of legs, {c['label']}")
               for c, m in zip(cs, ("*", "o", "D"))]
    hl = [c["r"]["stored_energy_linear_uJ"] for c in cs]
    fig, ax = plot_curves_vs_curvature(
        curves, ylabel=r"stored energy $e_0$ [$\mu$J]", markers=markers, hlines=hl,
        hlines_label=r"stored energy at $|\kappa_0| = |\kappa_0^{\rm max}|$",
        title=r"Stored energy of the latched shell, $L.\ biguttatus$ geometry")
    path = Path(outdir) / "si_stored_energy.png"
    fig.savefig(path, dpi=100 if quick else 200)
    plt.close(fig)
    return [path]


@register("elastica_shapes", "SI 'Non-linear model' (beyond the paper: shapes to the fold)")
def elastica_shapes(outdir: Path, quick: bool) -> list[Path]:
    """Latched weak-gravity shapes from the linear limit up to the fold of the branch."""
    from lamsa.plotting.elastica import plot_shapes

    # the same shapes in both modes (each latched state ~0.05 s): quick differs in dpi only
    Ks = (1.0, 4.0, 7.0, 10.0, 11.5, 12.5, 12.7)
    sts = [latched_state(K) for K in Ks]
    fig, ax = plot_shapes(sts, title=r"Latched elastica, weak gravity ($\beta\to\infty$)")
    path = Path(outdir) / "elastica_shapes.png"
    fig.savefig(path, dpi=100 if quick else 200)
    return [path]
