"""Figures of the efficiency against release time: main text Fig. 4 and SI fig:pessimal.

``fig4_efficiency`` (main text Fig. 4, efficiency vs tau, beta = 1 solid / 10 dashed,
H = 0.1, 1, 2, 10 dark to light, the jumping-hoops point) and ``si_pessimal``
(SI fig:pessimal: beta = 1 and 10, H = 0.1, found minima and predicted pessimal tau).
Also :func:`curves_to_dataset` (xarray) used by ``lamsa efficiency -o``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import register

__all__ = ["curves_to_dataset", "fig4_efficiency", "si_pessimal", "COMPARISON_POINTS"]

#: Measured points with a source, as (label, tau, efficiency [%], marker).  The main text
#: quotes "around 57%" for the jumping hoops of Yang et al. 2012 at tau ~ 0.  The paper
#: prints no efficiency values for L. biguttatus or for its curved strip, so no point is
#: drawn for them (docs/efficiency.md).
COMPARISON_POINTS = ((r"jumping hoops (Yang et al. 2012): $\approx 57\,\%$ at $\tau \approx 0$",
                      0.0, 57.0, "*"),)


def curves_to_dataset(curves, betas, Hs, *, found=None, predicted=None):
    """xarray.Dataset (dims damping, beta, tau) from EfficiencyCurve objects.

    The tau coordinate is the union of every curve's (adaptively refined) grid; a curve's
    values are NaN at tau it was not evaluated at (``evaluated`` says where it was).
    """
    import xarray as xr

    betas = [float(b) for b in betas]
    Hs = [float(h) for h in Hs]
    tau = np.unique(np.concatenate([np.asarray(c.tau, float) for c in curves]))
    shape = (len(Hs), len(betas), tau.size)
    data = {k: np.full(shape, np.nan) for k in ("efficiency_percent", "t_jump", "takeoff_velocity")}
    evaluated = np.zeros(shape, bool)
    kmax = max([len(f) for f in (found or [])] + [len(p) for p in (predicted or [])] + [1])
    pf = np.full(shape[:2] + (kmax,), np.nan)
    pp = np.full(shape[:2] + (kmax,), np.nan)
    for n, c in enumerate(curves):
        i, j = Hs.index(float(c.H)), betas.index(float(c.beta))
        idx = np.searchsorted(tau, c.tau)
        data["efficiency_percent"][i, j, idx] = c.efficiency_percent
        data["t_jump"][i, j, idx] = c.t_jump
        data["takeoff_velocity"][i, j, idx] = c.takeoff_velocity
        evaluated[i, j, idx] = True
        if found is not None:
            pf[i, j, :len(found[n])] = found[n]
        if predicted is not None:
            pp[i, j, :len(predicted[n])] = predicted[n]
    dims = ("damping", "beta", "tau")
    ds = xr.Dataset(
        {k: (dims, v) for k, v in data.items()} | {
            "evaluated": (dims, evaluated),
            "pessimal_tau_found": (("damping", "beta", "k"), pf),
            "pessimal_tau_predicted": (("damping", "beta", "k"), pp),
        },
        coords={"damping": Hs, "beta": betas, "tau": tau, "k": np.arange(kmax)},
        attrs={"method": "lamsa.core.shell.efficiency.efficiency_curve (adaptive; jump() "
                         "certified lift-off)",
               "efficiency_units": "percent of E0 (SI eq:stored_energy)",
               "pessimal_prediction": "re-derived SI eq:pessimal (n = 1 dip touches zero)"},
    )
    ds["efficiency_percent"].attrs["units"] = "%"
    return ds


def _curves(betas, Hs, tau, *, max_evaluations, **kw):
    # the column solver (issue 20): one march per (tau, H) serves every beta; the same
    # curves as efficiency_curve within the certified bounds (tests/test_efficiency_columns)
    from lamsa.core.shell.efficiency_columns import efficiency_curves

    return [c for h in Hs
            for c in efficiency_curves(list(betas), h, tau, max_evaluations=max_evaluations,
                                       **kw)]


@register("fig4_efficiency", "main text Fig. 4 (SI 'Efficiency of jumping')")
def fig4_efficiency(outdir: Path, quick: bool) -> list[Path]:
    """Efficiency against tau; beta = 1 solid, 10 dashed; H = 0.1, 1, 2, 10 dark to light."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lamsa.core.shell.efficiency import find_pessimal
    from lamsa.plotting.efficiency import plot_efficiency_curves

    Hs = (0.1, 1.0, 2.0, 10.0)
    # both modes on the column solver, the same 41 log-spaced tau refined adaptively;
    # quick mode stops at 400 points a curve: with 80 (25 tau) it missed or moved dips of
    # the full figure (tests/test_figures_checked.py compares the two)
    curves = _curves((1.0, 10.0), Hs, np.geomspace(1e-3, 10.0, 41),
                     max_evaluations=400 if quick else 1500)
    pess = [[m.tau for m in find_pessimal(c)] for c in curves]
    fig, ax = plot_efficiency_curves(curves, pessimal=pess, comparison=COMPARISON_POINTS,
                                     title=r"Efficiency of jumping $\mathcal{E}(\tau)$ "
                                           r"($\beta=1$ solid, $\beta=10$ dashed)")
    ax.text(0.99, 0.99, "L. biguttatus and strip: no efficiency values printed in the paper",
            transform=ax.transAxes, ha="right", va="top", fontsize=7, color="0.35")
    ax.set_ylim(1e-3, 100)
    path = Path(outdir) / "fig4_efficiency.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return [path]


@register("si_pessimal", "SI Fig. fig:pessimal (eq:pessimal)")
def si_pessimal(outdir: Path, quick: bool) -> list[Path]:
    """Efficiency for beta = 1 and 10, H = 0.1, with predicted pessimal tau (dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lamsa.core.shell.efficiency import find_pessimal, predicted_pessimal_taus
    from lamsa.plotting.efficiency import plot_pessimal

    H = 0.1
    curves, found, pred, pred_paper = [], [], [], []
    for beta, hi in ((1.0, 0.7), (10.0, 3.0)):
        if quick:
            # quick mode samples around the predicted dips (+-3 %), so that it shows them
            # like the full figure, with the column solver (~3 s a panel)
            from lamsa.sweep import efficiency_curve_columns

            near = [p * np.array([0.97, 0.985, 1.0, 1.015, 1.03])
                    for p in predicted_pessimal_taus(beta, H, hi)]
            tau = np.unique(np.concatenate([np.linspace(0.15, hi, 30)] + near))
            tau = tau[(tau >= 0.15) & (tau <= hi)]
            c = efficiency_curve_columns(beta, H, tau, max_evaluations=400, tau_rtol=1e-3)
        else:
            # the column solver (issue 20), as in fig4_efficiency
            from lamsa.core.shell.efficiency_columns import efficiency_curves

            c, = efficiency_curves([beta], H, np.linspace(0.15, hi, 60), max_evaluations=3000,
                                   tau_rtol=1e-4)
        curves.append(c)
        found.append([m.tau for m in find_pessimal(c)])
        tmax = float(c.tau[c.jumped].max()) if c.jumped.any() else hi
        pred.append(predicted_pessimal_taus(beta, H, tmax))
        pred_paper.append(predicted_pessimal_taus(beta, H, tmax, method="paper"))
    fig, axes = plot_pessimal(curves, found=found, predicted=pred, predicted_paper=pred_paper)
    path = Path(outdir) / "si_pessimal.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return [path]
