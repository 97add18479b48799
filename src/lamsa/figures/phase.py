"""Phase-diagram figures: main-text Fig. 2A/2B and SI Fig. phase (H = 0 and H = 0.01)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import register

FIG2_DAMPING = (0.0, 0.1, 0.5, 1.0)
FIG2B_DAMPING = (0.0, 0.1, 1.0)


def _save(fig, outdir: Path, name: str) -> Path:
    import matplotlib.pyplot as plt

    outdir.mkdir(parents=True, exist_ok=True)
    path = outdir / f"{name}.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def _fig2a_beta(quick: bool) -> np.ndarray:
    """beta of Fig. 2A: dense where the boundary bends (small beta), sparser where it is
    straight (large beta)."""
    n_small, n_large = (7, 8) if quick else (24, 24)
    return np.unique(np.concatenate((np.geomspace(0.15, 1.0, n_small),
                                     np.linspace(1.0, 10.0, n_large))))


@register("fig2a_phase_regions", "main text Fig. 2A")
def fig2a(outdir: Path, quick: bool) -> list[Path]:
    """Jumping region in (beta, tau) for several H, drawn from the certified boundary."""
    from lamsa.plotting.phase import plot_jump_regions
    from lamsa.sweep import boundary

    # every H in both modes: the H = 0 boundary is as cheap as the damped ones since the
    # bisection steps around the single grazing tau the compiled march leaves open
    # (lamsa.sweep.boundary), instead of handing it to jump() (seconds per point)
    beta = _fig2a_beta(quick)
    res = {H: boundary(beta, H, n_scan=24 if quick else 60, tol=3e-3 if quick else 1e-3)
           for H in FIG2_DAMPING}
    fig, _ = plot_jump_regions(res, beta_range=(0.0, 10.0))
    return [_save(fig, Path(outdir), "fig2a_phase_regions")]


@register("fig2b_phase_boundaries", "main text Fig. 2B")
def fig2b(outdir: Path, quick: bool) -> list[Path]:
    """Phase boundaries at small (beta, tau) with 24 beta/pi^3 and beta_crit."""
    from lamsa.plotting.phase import plot_boundaries
    from lamsa.sweep import boundary

    # extra beta just above beta_crit ~ 0.186, where the boundaries fall to the abscissa
    beta = np.unique(np.concatenate((np.linspace(0.15, 1.5, 10 if quick else 40),
                                     [0.19, 0.2, 0.21, 0.225, 0.25, 0.275])))
    res = {H: boundary(beta, H, n_scan=24 if quick else 80, tol=1e-3 if quick else 1e-4)
           for H in FIG2B_DAMPING}
    fig, _ = plot_boundaries(res)
    return [_save(fig, Path(outdir), "fig2b_phase_boundaries")]


def _si(outdir: Path, quick: bool, H: float, name: str) -> list[Path]:
    from lamsa.plotting.phase import plot_phase_slice
    from lamsa.sweep import sweep

    n = 16 if quick else 40
    ds = sweep(np.linspace(0.1, 6, n), np.linspace(0.02, 4, n), [H], progress=False)
    fig, ax = plot_phase_slice(ds, H, markers=True)
    ax.set_title(rf"Phase diagram of the jumping behaviour, $H = {H:g}$")
    return [_save(fig, Path(outdir), name)]


@register("si_phase_H0", "SI Fig. phase (A), H = 0")
def si_phase_h0(outdir: Path, quick: bool) -> list[Path]:
    """SI phase diagram at H = 0: jumps coloured by T_jump/T_1, failures grey."""
    return _si(outdir, quick, 0.0, "si_phase_H0")


@register("si_phase_H001", "SI Fig. phase (B), H = 0.01")
def si_phase_h001(outdir: Path, quick: bool) -> list[Path]:
    """SI phase diagram at H = 0.01."""
    return _si(outdir, quick, 0.01, "si_phase_H001")
