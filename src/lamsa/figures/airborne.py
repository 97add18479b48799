"""SI fig:airborne: fitting a(t) of the airborne strip with the fundamental mode.

The paper's experimental tracks are not available, so the figure is drawn from
tracks simulated by :func:`lamsa.tracks.simulate_tracks` (paper's strip, H = 2, noise
of 0.1 mm on every point) and says so in its title and legend.
"""

from __future__ import annotations

from pathlib import Path

from lamsa.figures import register

__all__ = ["airborne_fit"]


@register("si_airborne_fit", "SI Fig. S8 (fig:airborne)",
          "a(t) of the airborne strip and the fitted damped fundamental mode (simulated data)")
def airborne_fit(outdir: Path, quick: bool) -> list[Path]:
    """Simulated tracks of the paper's strip (H = 2) and their fit (SI fig:airborne)."""
    import matplotlib.pyplot as plt

    from lamsa.fitting import fit_tracks
    from lamsa.plotting.airborne import plot_airborne_fit
    from lamsa.tracks import TrackSimulation, simulate_tracks

    sim = TrackSimulation(H=2.0, noise=1e-4, seed=7, duration=0.12)  # both modes: 0.4 s CPU
    tracks = simulate_tracks(sim)
    fit = fit_tracks(tracks, length=sim.length, thickness=sim.thickness,
                     density=sim.density, modulus=sim.modulus)
    fig, _ = plot_airborne_fit(
        fit, simulated=True, truth=sim.H,
        title="SI Fig. S8: airborne strip, fundamental-mode fit (SIMULATED tracks, $H = 2$)",
    )
    path = Path(outdir) / "si_airborne_fit.png"
    fig.savefig(path, dpi=110 if quick else 160)
    plt.close(fig)
    return [path]
