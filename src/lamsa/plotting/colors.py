"""One colour per damping value H, the same in every figure (matplotlib only).

The paper's Fig. 4 draws "dark brown (small H) to yellow (large H) for H = 0.1, 1, 2, 10",
and Fig. 2 asks that "the color scheme of the boundaries in (A) is the same as the points in
(B)".  :func:`h_color` is a fixed function of H alone (not of the set of H a figure
happens to show), so H = 1 has one colour in Fig. 2A, 2B, Fig. 4 and everywhere else.

The scale is logarithmic in H + 0.01 over [0, 10] (H = 0 is the darkest colour, H >= 10
the lightest); the light end is a saturated gold, not the pale yellow of the ``YlOrBr``
map, so the largest H stays visible on white (beyond the paper: the paper's colours are
not published as values).
"""

from __future__ import annotations

import math

from matplotlib.colors import LinearSegmentedColormap, to_hex

__all__ = ["h_color", "h_colors", "H_CMAP", "H_RANGE"]

#: H range the scale spans (values outside are clipped to its ends)
H_RANGE = (0.0, 10.0)
_OFFSET = 0.01  # log scale of H + 0.01: H = 0 and H = 0.01 stay apart

#: dark brown -> red-brown -> orange -> gold; stops placed so that the paper's values
#: (0, 0.01, 0.1, 0.5, 1, 2, 10 at positions 0, 0.10, 0.35, 0.57, 0.67, 0.77, 1) differ
#: in hue, not only in lightness
H_CMAP = LinearSegmentedColormap.from_list(
    "lamsa_H", [(0.0, "#2b1303"), (0.35, "#7f3b08"), (0.57, "#c8400c"), (0.67, "#f07800"),
                (0.77, "#e0a800"), (1.0, "#a8a800")])


def _position(H: float) -> float:
    h = min(max(float(H), H_RANGE[0]), H_RANGE[1])
    lo, hi = math.log10(H_RANGE[0] + _OFFSET), math.log10(H_RANGE[1] + _OFFSET)
    return (math.log10(h + _OFFSET) - lo) / (hi - lo)


def h_color(H: float) -> str:
    """The colour of damping ``H`` (a hex string), identical in every lamsa figure."""
    H = float(H)
    if not math.isfinite(H) or H < 0:
        raise ValueError(f"H = {H!r}: the damping must be finite and >= 0")
    return to_hex(H_CMAP(_position(H)))


def h_colors(Hs) -> dict[float, str]:
    """{H: colour} for several damping values (:func:`h_color` of each)."""
    return {float(h): h_color(h) for h in Hs}
