"""Mechanical checks of a drawn figure (beyond the paper; docs/figures.md).

What a referee looks at first and a machine can check: no text artist overlaps another
or leaves the canvas, the axes fill a reasonable share of the figure, log-spaced data sit
on log axes, every line and marker family is explained by a legend (or a colour bar), the
legend inside the axes hides no more than a few per cent of the lines, the colour of each
damping value H is :func:`lamsa.plotting.colors.h_color`, symbols are
mathtext and no text speaks of the software's own history.

:func:`check_figure` returns a list of one-line problems (empty: the figure passes).  An
artist can opt out of the legend check with ``artist.set_gid("direct-label")`` when it
is labelled in place (a text next to it).
"""

from __future__ import annotations

import re

import numpy as np

__all__ = ["check_figure", "text_artists", "MIN_AXES_SHARE", "DIRECT_LABEL",
           "LEGEND_COVER_MAX", "figure_features", "compare_features", "quick_branches",
           "CURVE_TOL", "MARKER_TOL"]

#: smallest share of the canvas the axes (with their colour bars) must cover
MIN_AXES_SHARE = 0.30
#: largest share of the drawn lines (by length on the canvas) a legend may hide
LEGEND_COVER_MAX = 0.03
#: gid of an artist labelled in place (exempt from the legend check)
DIRECT_LABEL = "direct-label"
#: overlaps smaller than this many pixels (each way) are anti-aliasing, not a collision
_PX = 1.0

_PLAIN_SYMBOL = re.compile(r"\b(beta|tau|T_jump|T_1|T1|kappa0|kappa)\b")
_HISTORY = re.compile(r"\bissue\s*#?\d+", re.IGNORECASE)
#: Greek letters typed as characters and "H = 2" outside mathtext: the same symbols look
#: different from the mathtext ones next to them
_UNICODE_SYMBOL = re.compile("[\u0393\u03b2\u03ba\u03bc\u03c4\u03c9]")
_PLAIN_H = re.compile(r"(?<![A-Za-z_\\{])H\s*=\s*[-+]?[0-9.]")
#: a LaTeX cross-reference label ("SI eq:relaxation"): no reader can see it
_LATEX_LABEL = re.compile(r"\b(?:eq|fig|sec|tab):[A-Za-z]")
_H_LABEL = re.compile(r"(?<![A-Za-z_\\])H\s*=\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)")


def _ticklabels(axis):
    try:  # the tick labels matplotlib actually draws (inside the view interval)
        ticks = axis._update_ticks()
    except Exception:  # pragma: no cover - private API moved
        ticks = axis.get_major_ticks()
    out = []
    for t in ticks:
        for lab in (t.label1, t.label2):
            if lab.get_visible() and lab.get_text():
                out.append(lab)
    return out


def text_artists(fig):
    """Every visible, non-empty text the figure draws (titles, labels, ticks, legends...)."""
    from matplotlib.text import Text

    found, seen = [], set()

    def add(t):
        if isinstance(t, Text) and id(t) not in seen and t.get_visible() and t.get_text().strip():
            seen.add(id(t))
            found.append(t)

    for t in fig.texts:
        add(t)
    for sub in getattr(fig, "subfigs", []):
        found.extend(x for x in text_artists(sub) if id(x) not in seen)
    if getattr(fig, "_suptitle", None) is not None:
        add(fig._suptitle)
    for leg in fig.legends:
        for t in leg.get_texts():
            add(t)
        add(leg.get_title())
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for t in (ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label,
                  ax.xaxis.get_offset_text(), ax.yaxis.get_offset_text()):
            add(t)
        for axis in (ax.xaxis, ax.yaxis):
            for t in _ticklabels(axis):
                add(t)
        for t in ax.texts:
            add(t)
        leg = ax.get_legend()
        if leg is not None and leg.get_visible():
            for t in leg.get_texts():
                add(t)
            add(leg.get_title())
    return found


def _overlap(a, b) -> bool:
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return w > _PX and h > _PX


def _text_problems(fig, renderer) -> list[str]:
    out = []
    texts = text_artists(fig)
    boxes = [t.get_window_extent(renderer) for t in texts]
    W, H = fig.bbox.width, fig.bbox.height
    for t, b in zip(texts, boxes):
        if b.x0 < -_PX or b.y0 < -_PX or b.x1 > W + _PX or b.y1 > H + _PX:
            out.append(f"text {t.get_text()!r} leaves the canvas")
    for i in range(len(texts)):
        for j in range(i + 1, len(texts)):
            if _overlap(boxes[i], boxes[j]):
                out.append(f"text {texts[i].get_text()!r} overlaps {texts[j].get_text()!r}")
    for t in texts:
        s = t.get_text()
        plain = re.sub(r"\$[^$]*\$", "", s)  # outside mathtext
        m = _PLAIN_SYMBOL.search(plain)
        if m:
            out.append(f"text {s!r}: plain-text symbol {m.group(0)!r} (use mathtext)")
        m = _UNICODE_SYMBOL.search(plain) or _PLAIN_H.search(plain)
        if m:
            out.append(f"text {s!r}: symbol {m.group(0)!r} outside mathtext")
        if _LATEX_LABEL.search(s):
            out.append(f"text {s!r}: a LaTeX label (use words or the paper's numbers)")
        if _HISTORY.search(s):
            out.append(f"text {s!r} speaks of the software's history")
    return out


def _axes_share(fig, renderer) -> list[str]:
    area = 0.0
    for ax in fig.axes:
        if ax.get_visible():
            ax.apply_aspect()
            b = ax.get_window_extent(renderer)
            area += b.width * b.height
    share = area / (fig.bbox.width * fig.bbox.height)
    if share < MIN_AXES_SHARE:
        return [f"the axes cover {100 * share:.0f} % of the canvas (< {100 * MIN_AXES_SHARE:.0f} %)"]
    return []


def _geometric(values) -> bool:
    v = np.unique(np.asarray(values, dtype=float))
    v = v[np.isfinite(v)]
    if v.size < 5 or v[0] <= 0 or v[-1] / v[0] < 10:
        return False
    r = np.diff(np.log(v))
    return bool(np.ptp(r) <= 1e-3 * abs(r.mean()))


def _log_problems(fig) -> list[str]:
    from matplotlib.collections import PathCollection, QuadMesh

    out = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        cands = []
        for line in ax.lines:
            # the sampled (independent) coordinate only: y = exp(-x) on a linear grid is
            # geometric, and rightly drawn on linear axes
            cands.append((line.get_xdata(), []))
        for c in ax.collections:
            if isinstance(c, PathCollection):
                off = np.asarray(c.get_offsets())
                if off.ndim == 2 and off.shape[0]:
                    cands.append((off[:, 0], off[:, 1]))
            elif isinstance(c, QuadMesh):
                xy = np.asarray(c.get_coordinates())
                cands.append((xy[..., 0].ravel(), xy[..., 1].ravel()))
        for x, y in cands:
            for data, scale, name in ((x, ax.get_xscale(), "x"), (y, ax.get_yscale(), "y")):
                try:
                    geo = _geometric(np.asarray(data, dtype=float))
                except (TypeError, ValueError):
                    geo = False
                if geo and scale == "linear":
                    out.append(f"axes {ax.get_title()!r}: log-spaced {name} data on a linear "
                               f"{name} axis")
                    break
    return sorted(set(out))


def _rgba(c):
    from matplotlib.colors import to_rgba

    return tuple(round(float(v), 3) for v in to_rgba(c))


def _norm_ls(ls):
    return {"solid": "-", "dashed": "--", "dotted": ":", "dashdot": "-.", "None": "none",
            "none": "none", " ": "none", "": "none"}.get(ls, ls)


def _family(line):
    marker = line.get_marker()
    marker = "none" if marker in (None, "None", "none", "", " ") else str(marker)
    return (_rgba(line.get_color()), _norm_ls(line.get_linestyle()), marker)


def _is_zero_line(line) -> bool:
    """axhline(0)/axvline(0)-like reference lines (the axes of the plot, not data)."""
    x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
    return x.size == 2 and ((np.all(y == 0) and line.get_transform() != line.axes.transData)
                            or (np.all(x == 0) and line.get_transform() != line.axes.transData))


def _legend_handles(fig):
    handles = []
    legs = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    for leg in legs:
        handles.extend(getattr(leg, "legend_handles", None) or getattr(leg, "legendHandles", []))
    return handles


def _legend_problems(fig) -> list[str]:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fams = []
    for h in _legend_handles(fig):
        if isinstance(h, Line2D):
            fams.append(_family(h))
        elif isinstance(h, Patch):
            fams.append((_rgba(h.get_facecolor()), "patch", "none"))
    colours = {f[0][:3] for f in fams}
    styles = {f[1] for f in fams if f[1] != "patch"}
    marks = {f[2] for f in fams}
    out = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for line in ax.lines:
            if (not line.get_visible() or line.get_gid() == DIRECT_LABEL or _is_zero_line(line)
                    or len(np.atleast_1d(line.get_xdata())) == 0):
                continue
            fam = _family(line)
            if fam in fams:
                continue
            colour_ok = fam[0][:3] in colours
            # e.g. Fig. 3: colour = model, line style = modulus, each in its own entries
            style_ok = (fam[1] == "none" or fam[1] in styles) and (fam[2] == "none"
                                                                    or fam[2] in marks)
            if not (colour_ok and style_ok):
                out.append(f"axes {ax.get_title()!r}: a line family (colour {fam[0][:3]}, "
                           f"style {fam[1]!r}, marker {fam[2]!r}) is in no legend")
    return sorted(set(out))


def _h_colour_problems(fig) -> list[str]:
    from matplotlib.lines import Line2D

    from lamsa.plotting.colors import h_color

    out = []
    legs = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    for leg in legs:
        hs = getattr(leg, "legend_handles", None) or getattr(leg, "legendHandles", [])
        for h, t in zip(hs, leg.get_texts()):
            m = _H_LABEL.search(t.get_text())
            if m and isinstance(h, Line2D) and _rgba(h.get_color())[:3] != \
                    _rgba(h_color(float(m.group(1))))[:3]:
                out.append(f"legend entry {t.get_text()!r}: colour is not h_color(H)")
    return out


def _legend_cover_problems(fig, renderer) -> list[str]:
    """A legend inside its axes that hides more than LEGEND_COVER_MAX of the drawn line
    (sampled densely along each line, in display coordinates)."""
    out = []
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is None or not leg.get_visible() or not ax.get_visible():
            continue
        lb, ab = leg.get_window_extent(renderer), ax.get_window_extent(renderer)
        if not _overlap(lb, ab):
            continue  # outside its axes
        total = hidden = 0
        for line in ax.lines:
            if not line.get_visible() or _is_zero_line(line):
                continue
            try:
                xy = line.get_transform().transform(line.get_xydata())
            except (TypeError, ValueError):
                continue
            xy = xy[np.all(np.isfinite(xy), axis=1)]
            if len(xy) < 2:
                continue
            # resample every segment at ~2 px so long straight segments count fully
            pts = []
            for a, b in zip(xy[:-1], xy[1:]):
                n = int(min(max(np.hypot(*(b - a)) / 2.0, 1), 2000))
                pts.append(a + (b - a) * np.linspace(0, 1, n, endpoint=False)[:, None])
            pts = np.concatenate(pts)
            inside_ax = ((pts[:, 0] >= ab.x0) & (pts[:, 0] <= ab.x1) & (pts[:, 1] >= ab.y0)
                         & (pts[:, 1] <= ab.y1))
            pts = pts[inside_ax]
            total += len(pts)
            hidden += int(((pts[:, 0] > lb.x0) & (pts[:, 0] < lb.x1) & (pts[:, 1] > lb.y0)
                           & (pts[:, 1] < lb.y1)).sum())
        if total and hidden / total > LEGEND_COVER_MAX:
            out.append(f"axes {ax.get_title()!r}: the legend hides {100 * hidden / total:.0f} % "
                       "of the drawn lines")
    return out


def check_figure(fig) -> list[str]:
    """Every problem :mod:`lamsa.figures.checks` finds in ``fig`` (one line each)."""
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    return (_text_problems(fig, renderer) + _axes_share(fig, renderer) + _log_problems(fig)
            + _legend_problems(fig) + _legend_cover_problems(fig, renderer)
            + _h_colour_problems(fig))


# -- quick mode against full mode (docs/figures.md, "Quick and full mode") ------------------

#: largest distance of a quick curve from the full one, as a share of the axes (x or y
#: range; log axes in decades): about 4 px on a 400 px axes, "the same curve, coarser"
CURVE_TOL = 0.02
#: largest distance of a quick marker (a dip, a found point) from the nearest full one and
#: back, as a share of the axes width (log axes in decades)
MARKER_TOL = 0.02

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _masked(s: str) -> str:
    """A title or note with its numbers masked: grid sizes (N = 16 vs N = 64) differ by
    mode, the words may not."""
    return _NUMBER.sub("#", s)


def _plotted(line) -> bool:
    return (line.get_visible() and not _is_zero_line(line)
            and len(np.atleast_1d(line.get_xdata())) > 0)


def figure_features(fig) -> dict:
    """What a figure draws, for comparing quick mode with full mode (beyond the paper).

    Per visible axes, in order: title and notes (numbers masked), axis labels and scales,
    the legend entries, the line families (colour, style, marker) and the kinds of
    collections (regions, meshes, scatters), plus the lines' data for
    :func:`compare_features`.  Figure legends and the suptitle count as axes entry
    ``"figure"``.
    """
    axes = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        leg = ax.get_legend()
        lines = [ln for ln in ax.lines if _plotted(ln)]
        axes.append({
            "title": _masked(ax.get_title()),
            "labels": (ax.get_xlabel(), ax.get_ylabel()),
            "scales": (ax.get_xscale(), ax.get_yscale()),
            "legend": sorted(t.get_text() for t in leg.get_texts()) if leg else [],
            "families": sorted({_family(ln) for ln in lines}),
            "collections": sorted({type(c).__name__ for c in ax.collections
                                   if c.get_visible()}),
            "notes": sorted(_masked(t.get_text()) for t in ax.texts
                            if t.get_visible() and t.get_text().strip()),
            "_lines": [(_family(ln), np.asarray(ln.get_xdata(), float),
                        np.asarray(ln.get_ydata(), float)) for ln in lines],
            "_limits": (ax.get_xlim(), ax.get_ylim()),
        })
    sup = getattr(fig, "_suptitle", None)
    return {"axes": axes,
            "figure": {"suptitle": _masked(sup.get_text()) if sup is not None else "",
                       "legend": sorted(t.get_text() for leg in fig.legends
                                        for t in leg.get_texts())}}


def _to_axis(v, scale, lim):
    """Data values as a share of the axes (log axes: in decades over the visible range)."""
    v = np.asarray(v, float)
    lo, hi = min(lim), max(lim)
    if scale == "log":
        with np.errstate(divide="ignore", invalid="ignore"):
            return (np.log10(v) - np.log10(lo)) / (np.log10(hi) - np.log10(lo))
    return (v - lo) / (hi - lo)


def _curve_gap(q, f, scales, lims) -> float:
    """Largest distance (axes share) of a quick sample from the full curve as drawn: the
    polyline through the full samples, broken where they are not finite.  A distance in
    the plane, not in y alone: at a jump or a steep dip a coarse sample sits on the full
    curve's steep segment."""
    pq = np.column_stack((_to_axis(q[1], scales[0], lims[0]), _to_axis(q[2], scales[1], lims[1])))
    pf = np.column_stack((_to_axis(f[1], scales[0], lims[0]), _to_axis(f[2], scales[1], lims[1])))
    pq = pq[np.all(np.isfinite(pq), 1)]
    good = np.all(np.isfinite(pf), 1)
    if pq.size == 0 or not good.any():
        return 0.0 if pq.size == 0 else np.inf
    seg = good[:-1] & good[1:]
    a, b = pf[:-1][seg], pf[1:][seg]
    lone = pf[good]  # isolated finite samples count as points
    d = np.min(np.hypot(*(pq[:, None, :] - lone[None, :, :]).transpose(2, 0, 1)), axis=1)
    if a.size:
        ab = b - a
        L2 = np.maximum(np.sum(ab * ab, 1), 1e-300)
        t = np.clip(np.einsum("qsk,sk->qs", pq[:, None, :] - a[None], ab) / L2, 0.0, 1.0)
        near = a[None] + t[..., None] * ab[None]
        d = np.minimum(d, np.min(np.hypot(*(pq[:, None, :] - near).transpose(2, 0, 1)), axis=1))
    return float(d.max())


def _marker_gap(q, f, scales, lims) -> float:
    """Largest distance in x (axes share, both ways) between the quick and the full markers:
    where a dip or a found point is (its depth is resolved better in full mode)."""
    xq, xf = _to_axis(q[1], scales[0], lims[0]), _to_axis(f[1], scales[0], lims[0])
    xq, xf = xq[np.isfinite(xq)], xf[np.isfinite(xf)]
    if xq.size == 0 or xf.size == 0:
        return 0.0 if xq.size == xf.size else np.inf
    d = np.abs(xq[:, None] - xf[None, :])
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def compare_features(quick: dict, full: dict, *, curve_tol: float = CURVE_TOL,
                     marker_tol: float = MARKER_TOL, numeric: bool = True) -> list[str]:
    """How quick mode's figure differs from full mode's (beyond the paper; one line each).

    The plan must be identical: the same panels, titles and notes (numbers masked), axis
    labels and scales, legend entries, line families and kinds of regions.  With
    ``numeric``, the features must agree within the drawing: every sample of a quick
    curve within ``curve_tol`` of the axes from the full curve of the same family (matched
    in order) as drawn, and the markers (dips, found points: lines of markers only) within
    ``marker_tol`` of the axes width from the full ones in x, both ways (quick mode may
    not miss a dip, nor show one full mode has not).
    """
    out = []
    if quick["figure"] != full["figure"]:
        out.append(f"figure: quick {quick['figure']} vs full {full['figure']}")
    if len(quick["axes"]) != len(full["axes"]):
        return out + [f"{len(quick['axes'])} panels in quick mode, {len(full['axes'])} in full"]
    for k, (a, b) in enumerate(zip(quick["axes"], full["axes"])):
        name = f"panel {k} ({b['title']!r})"
        for key in ("title", "labels", "scales", "legend", "families", "collections", "notes"):
            if a[key] != b[key]:
                out.append(f"{name}: {key} differ: quick {a[key]} vs full {b[key]}")
        if not numeric or a["families"] != b["families"]:
            continue
        lims = b["_limits"]
        for fam in b["families"]:
            qs = [ln for ln in a["_lines"] if ln[0] == fam]
            fs = [ln for ln in b["_lines"] if ln[0] == fam]
            if len(qs) != len(fs):
                out.append(f"{name}: {len(qs)} lines of family {fam} in quick mode, "
                           f"{len(fs)} in full")
                continue
            markers = fam[1] == "none"
            for q, f in zip(qs, fs):
                gap = (_marker_gap if markers else _curve_gap)(q, f, b["scales"], lims)
                tol = marker_tol if markers else curve_tol
                if gap > tol:
                    what = "markers" if markers else "curve"
                    out.append(f"{name}: {what} of family {fam} lie {gap:.3f} of the axes from "
                               f"full mode's (> {tol})")
    return out


#: figures whose ``quick`` branches change how the curves are computed, not what is drawn
#: (found by :func:`quick_branches`; docs/figures.md): each with its reason
QUICK_SAMPLING_ONLY = {
    "si_pessimal": "quick: 30 tau plus +-1.5 % and +-3 % around every predicted dip; full: "
                   "60 tau refined to 3000 points (the same two panels and dips)",
    "shell_protocol_efficiency": "quick: 6 tau per curve at 101 modes; full: 48 at "
                                 "converged modes (the same 6 curves)",
}


def _numbers_masked(node) -> str:
    """The expression's syntax tree with every number (and None) replaced by 0."""
    import ast
    import copy

    node = copy.deepcopy(node)
    for n in ast.walk(node):
        # numbers, and None (a default: modes=None is "converged" against 101 modes)
        if isinstance(n, ast.Constant) and (n.value is None or (
                isinstance(n.value, (int, float)) and not isinstance(n.value, bool))):
            n.value = 0
    return ast.dump(node, annotate_fields=False)


def quick_branches(func) -> list[str]:
    """Every use of ``quick`` in a figure function (and the functions of its module it
    hands ``quick`` to) that may change what the figure draws (beyond the paper).

    Allowed without comment: ``A if quick else B`` where A and B differ in numbers only
    (``16 if quick else 64``, ``np.linspace(0, 1, 12) if quick else np.linspace(0, 1,
    60)``, ``(7, 8) if quick else (24, 24)``: grid sizes, tolerances, dpi).  Reported:
    ``if quick:`` statements, conditional expressions that differ otherwise (a tuple of
    another length, other names or calls), and any other use.  A choice between equally
    many other numbers passes too: the rendered comparison (:func:`compare_features`)
    is what catches those.  Returns one line per use, "module:line: source".
    """
    import ast
    import inspect
    import sys
    import textwrap

    module = sys.modules[func.__module__]
    src_all = inspect.getsource(module)
    tree = ast.parse(src_all)
    defs = {n.name: n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    out, seen, todo = [], set(), [(func.__name__, "quick")]
    while todo:
        name, param = todo.pop()
        if (name, param) in seen or name not in defs:
            continue
        seen.add((name, param))
        node = defs[name]
        parents = {}
        for p in ast.walk(node):
            for c in ast.iter_child_nodes(p):
                parents[c] = p
        for n in ast.walk(node):
            if not (isinstance(n, ast.Name) and n.id == param and isinstance(n.ctx, ast.Load)):
                continue
            arg, p = n, parents.get(n)
            while (isinstance(p, ast.Call) and isinstance(p.func, ast.Name)
                   and p.func.id == "bool" and p.args == [arg]):
                arg, p = p, parents.get(p)  # bool(quick) is quick
            ok = False
            if isinstance(p, ast.IfExp) and p.test is arg:
                ok = _numbers_masked(p.body) == _numbers_masked(p.orelse)
            elif isinstance(p, (ast.Call, ast.keyword)):
                call = parents.get(p) if isinstance(p, ast.keyword) else p
                callee = call.func.id if isinstance(call.func, ast.Name) else None
                args = list(call.args)
                if callee == "shared" and args and isinstance(args[0], ast.Name):
                    # lamsa.figures.shared(func, *args): handed on to func
                    callee, args = args[0].id, args[1:]
                if callee in defs:  # handed on: follow it into that function
                    target = defs[callee]
                    pos = [a.arg for a in target.args.args]
                    if isinstance(p, ast.keyword):
                        todo.append((callee, p.arg))
                        ok = True
                    elif arg in args and args.index(arg) < len(pos):
                        todo.append((callee, pos[args.index(arg)]))
                        ok = True
            if not ok:
                line = src_all.splitlines()[n.lineno - 1]
                out.append(f"{module.__name__}:{n.lineno}: {textwrap.dedent(line).strip()}")
    return sorted(set(out))
