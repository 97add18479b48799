"""The latch figures (docs/latch.md): zone heat map and the force fit, drawn from results."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from lamsa.core.latch import stuck_threshold  # noqa: E402
from lamsa.figures import latch as FL  # noqa: E402
from lamsa.plotting.latch import plot_latch_zone  # noqa: E402


def _fake_zone(n=5):
    """A zone Dataset of the shape zone_map returns (plotting never solves: no runs here)."""
    F = np.geomspace(*FL.ZONE_FORCES, n)
    R = np.geomspace(*FL.ZONE_RADII, n)
    v = np.outer(np.log(F), -np.log(R))
    stuck = np.zeros((n, n), bool)
    stuck[0] = True
    dims = ("motor_force", "latch_radius")
    return xr.Dataset({"takeoff_velocity": (dims, np.where(stuck, 0.0, v)),
                       "stuck": (dims, stuck)},
                      coords={"motor_force": F, "latch_radius": R})


def test_zone_plot_has_mathtext_labels_units_and_the_stuck_boundary():
    maps = {r"point mass ($\beta = 5$)": _fake_zone(), r"shell ($\beta = 1$)": _fake_zone()}
    fig, axes = plot_latch_zone(maps, stuck_force=stuck_threshold(0.0, 0.1), note=FL.ZONE_NOTE)
    assert len(axes) == 2
    for ax in axes:
        assert "$" in ax.get_xlabel() and "$" in ax.get_ylabel()
        assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
        assert "beta" not in ax.get_title().replace(r"\beta", "")  # no plain-text groups
        # the dashed closed-form stuck line F_m/F_0 = mu = 0.1
        ys = [ln.get_ydata()[0] for ln in ax.get_lines()]
        assert any(abs(y - 0.1) < 1e-12 for y in ys)
    texts = " ".join(t.get_text() for t in fig.texts)
    assert "v_s" in texts and "L" in texts  # the units and groups are defined
    cbar_labels = [a.get_ylabel() for a in fig.axes if a not in axes]
    assert any("V/v_s" in s for s in cbar_labels)
    fig.canvas.draw()  # mathtext parses


def test_zone_sizes_are_bounded_and_useful():
    for body, (quick, full) in FL.ZONE_SIZES.items():
        assert 6 <= quick <= full <= 32, body  # a heat map, not a 3 x 3 grid; bounded cost
    assert FL.ZONE_FORCES[0] < 0.1 < FL.ZONE_FORCES[1]  # the stuck boundary is in view
