"""``index.html``: a contact sheet of the figures of ``lamsa reproduce`` (beyond the paper).

Every figure with the paper's caption (transcribed from the LaTeX source, citations
dropped) and what lamsa draws differently, so that a person reviews them all at a glance.
Figures beyond the paper say so instead of quoting a caption.
"""

from __future__ import annotations

import html
import os
import tempfile
from pathlib import Path

__all__ = ["CAPTIONS", "CHANGES", "write_contact_sheet", "MARKER"]

#: first line of a sheet lamsa wrote (such a sheet is replaced without --overwrite)
MARKER = "<!-- lamsa contact sheet -->"

#: the paper's caption of each figure (main text / SI), as printed
CAPTIONS = {
    "fig2a_phase_regions":
        "(A) Phase diagram of the dimensionless elasticity (β) and latch release times (τ) "
        "for which jumping is possible with different values of the damping H. (B) Phase "
        "boundaries at different values of parameter H and small (β, τ). The color scheme "
        "of the boundaries in (A) is the same as the points in (B).",
    "fig2b_phase_boundaries":
        "(A) Phase diagram of the dimensionless elasticity (β) and latch release times (τ) "
        "for which jumping is possible with different values of the damping H. (B) Phase "
        "boundaries at different values of parameter H and small (β, τ). The color scheme "
        "of the boundaries in (A) is the same as the points in (B).",
    "fig3_latch_force":
        "Latch force of a fully indented shell as a function of the shell's natural "
        "curvature given by the linearized theory (in red) and the non-linear model (in "
        "blue). Re-dimensionalization was done using geometrical parameters from "
        "Laemophloeus biguttatus and E ~ 10 kPa (solid curves); E ~ 9.25 kPa (dashed "
        "curves); E ~ 14.9 kPa (dot-dashed curves).",
    "fig4_efficiency":
        "Energy efficiency of jumping of a curved shell (the ratio of translational kinetic "
        "energy at T = T_off to stored energy at T = 0) as a function of the latch lifting "
        "time scale. Theoretical predictions from linearized theory are depicted by solid "
        "(β = 1) and dashed (β = 10) curves. Scaled values of the efficiency for L. "
        "biguttatus, jumping hoops, and our experiments with a curved strip are included "
        "as symbols. Curve colors range from dark brown (small H) to yellow (large H) for "
        "H = 0.1, 1, 2, 10.",
    "si_phase_H0":
        "Phase diagram of the jumping behavior of a curved shell on a flat surface at "
        "different values of the damping H = 0 (A), and H = 0.01 (B). [...] there is a "
        "jumping phase (shaded in green) and a non-jumping phase (shaded in white). Grey "
        "stars indicate failed attempts and dots indicate jumps with jumping time T_jump "
        "given by the color bar to the right. The asymptotic expression for the phase "
        "boundary is plotted with a blue dashed line.",
    "si_pessimal":
        "Efficiency of jumping for β = 1 in panel (A), and β = 10 in panel (B); H = 0.1 "
        "for both (A) and (B). Predicted pessimal values of τ from the numerical roots of "
        "the pessimal condition are plotted as vertical dashed lines.",
    "si_stored_energy":
        "Energy stored (gravitational + bending) of a latched cylindrical shell, with "
        "dimensions as per Laemophloeus biguttatus, as a function of the shell curvature "
        "(linearized theory in red and the non-linear model in blue). Gray symbols denote "
        "the stored energy per attachment point (or pair of legs for larvae) [...] (star "
        "for E ~ 10 kPa, circle for E ~ 9.25 kPa, and diamond for E ~ 14.9 kPa). Horizontal "
        "dashed lines show the stored energy at |κ0| = |κ0^max| for the different cases.",
    "si_airborne_fit":
        "Fitting the amplitude a(t) in the experiments with the fundamental mode of the "
        "linearized theory.",
    "si_release_protocols":
        "Force-controlled latch release following three different loading protocols and "
        "with different values of the time constant τ.",
    "si_massspring":
        "Dependence of the jumping efficiency of a LaMSA mechanism in a simplified 1D "
        "mass-spring system for different unloading protocols and time constants τ. (A) "
        "Jumping time, defined as the smallest root of Z_1(T) - (μ/β + 1). (B) Velocity at "
        "the jumping time derived from the analytic solutions.",
}
CAPTIONS["si_phase_H001"] = CAPTIONS["si_phase_H0"]

#: what lamsa draws differently from the paper's figure (and why)
CHANGES = {
    "fig2a_phase_regions":
        "Region edges are the certified boundary curve (lamsa boundary: a scan, then every "
        "change of outcome bisected), not grid cells. Colours of H from the one colour "
        "function h_color(H), shared with Fig. 2B and Fig. 4. Quick mode: the same four H "
        "and the same boundaries, at 14 β (full: 47) to a relative 3e-3 (full: 1e-3).",
    "fig2b_phase_boundaries":
        "Both estimates of β_crit are drawn (the asymptotic 0.186 and the first estimate "
        "5/48), with the asymptote 24β/π³. Colours: h_color(H), as Fig. 2A.",
    "fig3_latch_force":
        "The dotted line marks the larva's |κ0| = 1.69 mm⁻¹. Below β = 5/48 (grey band) "
        "the linearized force changes sign: the shell's weight alone presses its centre "
        "to the floor and the latch would have to pull (SI condition on β_crit) - physics "
        "of the linear theory, not a numerical artefact. Square cross-section (the "
        "assumption that reproduces the printed 0.2 mN; docs/cases.md).",
    "fig4_efficiency":
        "Pessimal τ (local minima found) are circles. No symbols for L. biguttatus and "
        "the strip: the paper prints no efficiency values for them. The largest H is gold, "
        "not pale yellow, so that it shows on white. Both modes: all eight curves on the "
        "column solver from the same 41 τ, refined to 400 points each in quick mode, 1500 "
        "in full mode.",
    "si_phase_H0":
        "T_1 = 2π/ω1 is written on the colour bar; the shading is the grid cells that "
        "jumped (no interpolated contour, which cut a notch at β ≈ 2.7).",
    "si_pessimal":
        "Both the re-derived pessimal condition (dashed) and the condition as printed "
        "(dotted) are drawn, with the minima found (circles; docs/efficiency.md). Quick "
        "mode samples around the predicted dips, so that it shows them.",
    "si_stored_energy":
        "One legend entry each for model (colour), modulus (line style), symbols and the "
        "horizontal lines.",
    "si_airborne_fit":
        "The paper's tracks are not available: simulated tracks of the paper's strip "
        "(H = 2, 0.1 mm noise), labelled as such.",
    "si_release_protocols": "As printed.",
    "si_massspring": "Computed from the closed forms, not Chebfun; same parameters.",
    "release_beta10_tau0.01_H0.1":
        "Not a figure of the paper: R(T) up to lift-off and the shape Z(X, T) of one release "
        "(SI eq:R and eq:Z), as lamsa plot-release draws it.",
    "elastica_shapes":
        "Not a figure of the paper (SI 'Non-linear model' describes the shapes in words): "
        "latched weak-gravity elastica up to the fold of the branch; the vertical scale is "
        "stretched (the factor is on the axis label), the legend beside the axes.",
}
CHANGES["si_phase_H001"] = CHANGES["si_phase_H0"]


def _figure_files(out: Path, name: str) -> list[Path]:
    return sorted(p for p in out.glob(f"{name}.*")
                  if p.suffix.lower() in (".png", ".svg", ".jpg", ".gif"))


def write_contact_sheet(out, figures, *, quick: bool, overwrite: bool = False) -> Path:
    """Write ``out/index.html`` listing every figure of ``figures`` (the registry: name ->
    Figure) whose files are in ``out``; returns its path.

    An existing ``index.html`` that lamsa did not write is kept unless ``overwrite``
    (FileExistsError); the file is written atomically.
    """
    out = Path(out)
    dest = out / "index.html"
    if dest.exists() and not overwrite:
        try:
            ours = dest.read_text(encoding="utf-8", errors="replace").startswith(MARKER)
        except OSError:
            ours = False
        if not ours:
            raise FileExistsError(f"{dest}: exists and lamsa did not write it; pass --overwrite")
    rows = []
    for name, fig in figures.items():
        files = _figure_files(out, name)
        if not files:
            continue
        caption = CAPTIONS.get(name)
        cap_html = (f"<p><b>Paper ({html.escape(fig.paper_ref)}):</b> {html.escape(caption)}</p>"
                    if caption else
                    f"<p><b>{html.escape(fig.paper_ref)}</b>: not a figure of the paper. "
                    f"{html.escape(fig.description)}</p>")
        change = CHANGES.get(name)
        change_html = f"<p><b>What lamsa changed:</b> {html.escape(change)}</p>" if change else ""
        imgs = "".join(f'<a href="{html.escape(p.name)}"><img src="{html.escape(p.name)}" '
                       f'alt="{html.escape(name)}"></a>' for p in files)
        rows.append(f'<section id="{html.escape(name)}"><h2>{html.escape(name)}</h2>{imgs}'
                    f"{cap_html}{change_html}</section>")
    mode = "quick mode (coarse grids)" if quick else "full mode"
    doc = (f"{MARKER}\n<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           "<title>lamsa reproduce: contact sheet</title><style>"
           "body{font-family:sans-serif;max-width:1400px;margin:auto;padding:1em}"
           "section{display:inline-block;vertical-align:top;width:440px;margin:8px;"
           "padding:8px;border:1px solid #ccc}img{width:100%}h2{font-size:1em}"
           "p{font-size:0.85em}</style></head><body>"
           f"<h1>lamsa reproduce: {len(rows)} figures, {mode}</h1>"
           "<p>Each figure with the caption of the paper (Shape matters, main text and SI) "
           "and what lamsa draws differently. Click a figure for full size.</p>"
           + "\n".join(rows) + "</body></html>\n")
    fd, tmp = tempfile.mkstemp(prefix=".index-", suffix=".html", dir=out)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(doc)
        os.replace(tmp, dest)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return dest
