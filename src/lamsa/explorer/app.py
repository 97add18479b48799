"""The explorer page: Panel layout and callbacks (docs/explore.md).  Computes nothing itself.

Every number is asked of :mod:`lamsa.explorer.compute`, which calls the library.  Solves
run on worker threads (one per kind: the jump, the phase slice, the efficiency curve,
the rod) and their results are pushed to the page on the server's next tick, so the
page never freezes; each request carries a generation number and a result that is
older than the latest request is dropped.
"""

from __future__ import annotations

import html
import json
import logging
import math
import threading
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import numpy as np
import panel as pn
from bokeh.events import Tap
from bokeh.models import (
    ColorBar,
    ColumnDataSource,
    CustomJSTickFormatter,
    FixedTicker,
    Label,
    LinearColorMapper,
    Range1d,
    Span,
)
from bokeh.plotting import figure

from . import compute as C

__all__ = ["Explorer", "create_app", "PHASE_FRAME"]

log = logging.getLogger("lamsa.explorer")

#: phase diagram frame (inner plot area) in CSS pixels, and its left/top borders: fixed so
#: that a click at a pixel maps to a known (beta, tau) (the browser test relies on it)
PHASE_FRAME = {"width": 420, "height": 330, "left": 80, "top": 40}

_INTRO = """
**A curved strip, held flat by a latch, jumps when the latch lets go.** Choose the strip's
groups on the left: **β** compares its bending stiffness with its weight, **τ** is how long
the latch takes to let go, **H** the damping by the air. The shell lifts off at the first
time **T_jump** its ends stop pushing on the floor (the end reaction **R** falls to zero);
the **efficiency** is the share of the stored elastic energy that leaves as the kinetic energy
of the jump. Click the phase diagram to pick a point. Everything is dimensionless
(Suñé et al., *Shape matters*, SI); `lamsa jump` on the command line gives the same numbers.
"""

#: style of the number tables (each pane has its own shadow root, so each carries it)
_TABLE_STYLE = ('<style>.lamsa-table{font-size:12px}.lamsa-table th{text-align:left;'
                'padding-right:8px;font-weight:normal;color:#555}.lamsa-table td{'
                'font-family:monospace;font-size:11px;word-break:break-all}</style>')
_ERR_STYLE = {"color": "#b00020", "font-size": "12px"}
_COLOUR_BY = {"T_jump": "t_jump", "T_jump / T1": "t_jump_over_T1",
              "efficiency [%]": "efficiency_percent"}


def _span(cls: str, text: str, style: str = "") -> str:
    """Text in a span with a class (a test or a stylesheet can find it in the pane)."""
    st = f' style="{style}"' if style else ""
    return f'<span class="{cls}"{st}>{html.escape(text)}</span>'


def _fmt(v) -> str:
    """A number of the numbers panel: the JSON value exactly (round-trip floats)."""
    if isinstance(v, dict):
        return html.escape(json.dumps(v))
    return html.escape(json.dumps(v))


class Explorer:
    """One browser session: the widgets, figures and the callbacks that wire them."""

    def __init__(self, params: C.Params | None = None):
        self.doc = pn.state.curdoc
        self.p = params or C.Params()
        self.view: C.JumpView | None = None
        self.phase = None
        self.phase_n = 0
        self.eff: C.EfficiencyView | None = None
        self.rod: C.RodView | None = None
        self._gen = {"jump": 0, "phase": 0, "eff": 0, "rod": 0, "device": 0}
        self._lock = threading.Lock()
        self._pools = {k: ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"explore-{k}")
                       for k in self._gen}
        self._syncing = False
        self._build_controls()
        self._build_phase()
        self._build_jump()
        self._build_efficiency()
        self._build_rod()
        self._build_numbers()
        self._build_device()
        self.layout = self._layout()
        self._started = False
        self.request_jump()  # the phase slice and the efficiency follow the first jump

    # ------------------------------------------------------------------ plumbing
    def _push(self, fn):
        """Run ``fn`` on the server's event loop (with the document lock), or now.

        Bokeh models (sources, spans, ranges) are changed only in such callbacks: Panel
        runs widget callbacks without the document lock.
        """
        if self.doc is not None and getattr(self.doc, "session_context", None) is not None:
            self.doc.add_next_tick_callback(fn)
        else:
            fn()

    def _submit(self, kind: str, job, *args):
        with self._lock:
            self._gen[kind] += 1
            gen = self._gen[kind]

        def run():
            if gen != self._gen[kind]:
                return  # superseded before it started
            try:
                job(gen, *args)
            except C.FieldError as exc:
                self._push(partial(self._field_error, exc.field, str(exc), kind))
            except ValueError as exc:
                self._push(partial(self._status_error, kind, str(exc)))
            except Exception as exc:  # never a traceback on the page or a dead server
                log.exception("explorer %s job failed", kind)
                self._push(partial(self._status_error, kind,
                                   f"internal error ({type(exc).__name__}): {exc}"))

        self._pools[kind].submit(run)

    def _current(self, kind: str, gen: int) -> bool:
        return gen == self._gen[kind]

    def close(self):
        for pool in self._pools.values():
            pool.shutdown(wait=False, cancel_futures=True)

    # ------------------------------------------------------------------ controls
    def _build_controls(self):
        p = self.p
        tick = "return (10 ** tick).toPrecision(3)"

        def log_slider(name, lo, hi, value):
            return pn.widgets.FloatSlider(
                name=name, start=math.log10(lo), end=math.log10(hi), step=0.01,
                value=min(max(math.log10(value), math.log10(lo)), math.log10(hi)),
                format=CustomJSTickFormatter(code=tick), width=260,
                css_classes=[f"lamsa-{name.split()[0]}-slider"])

        self.beta_slider = log_slider("beta (log)", *C.BETA_RANGE, p.beta)
        self.tau_slider = log_slider("tau (log)", *C.TAU_RANGE, max(p.tau, C.TAU_RANGE[0]))
        self.H_slider = pn.widgets.FloatSlider(name="H", start=0.0, end=20.0, step=0.05,
                                               value=min(p.H, 20.0), width=260,
                                               css_classes=["lamsa-H-slider"])
        self.fields = {}
        self.errors = {}
        for key, label, value in (("beta", "β (elastogravity number, > 0)", p.beta),
                                  ("tau", "τ (release time, ≥ 0)", p.tau),
                                  ("H", "H (damping, ≥ 0)", p.H),
                                  ("modes", "modes (converged | paper | N)", p.modes)):
            self.fields[key] = pn.widgets.TextInput(name=label, value=str(value), width=140,
                                                    css_classes=[f"lamsa-{key}-input"])
            self.errors[key] = pn.pane.HTML("", width=190, styles=_ERR_STYLE,
                                            css_classes=[f"lamsa-{key}-error"])
        self.protocol = pn.widgets.Select(name="release protocol", options=list(C.PROTOCOLS),
                                          value=p.protocol, width=140)
        self.sign = pn.widgets.Select(name="curvature sign", value=p.sign, width=140,
                                      options={"-1 (arch, the paper's)": -1, "+1": 1})
        self.colour_by = pn.widgets.Select(name="colour the phase diagram by",
                                           options=list(_COLOUR_BY), value="T_jump", width=200)
        self.status = pn.pane.HTML("", css_classes=["lamsa-status"], width=300,
                                   styles={"font-size": "12px"})
        for key in ("beta", "tau", "H", "modes"):
            self.fields[key].param.watch(partial(self._on_field, key), "value")
        self.beta_slider.param.watch(partial(self._on_slider, "beta"), "value_throttled")
        self.tau_slider.param.watch(partial(self._on_slider, "tau"), "value_throttled")
        self.H_slider.param.watch(partial(self._on_slider, "H"), "value_throttled")
        self.protocol.param.watch(lambda e: self._changed({"protocol"}), "value")
        self.sign.param.watch(lambda e: self._changed({"sign"}), "value")
        self.colour_by.param.watch(lambda e: self._push(self._draw_phase), "value")

    def _on_slider(self, key, event):
        if self._syncing or event.new is None:
            return
        v = 10 ** event.new if key in ("beta", "tau") else event.new
        self.fields[key].value = f"{v:.4g}"  # the field holds the value used: what you see

    def _on_field(self, key, event):
        if self._syncing:
            return
        self._changed({key})

    def _read(self) -> C.Params:
        """Validate every field; show each message next to its field; raise if any is bad."""
        parsers = {"beta": C.parse_beta, "tau": C.parse_tau, "H": C.parse_damping,
                   "modes": C.parse_modes_field}
        vals, bad = {}, False
        for key, parse in parsers.items():
            try:
                vals[key] = parse(self.fields[key].value)
                self._error(key, "")
            except C.FieldError as exc:
                self._error(key, str(exc))
                bad = True
        if bad:
            raise C.FieldError("", "fix the fields marked in red")
        return C.Params(vals["beta"], vals["tau"], vals["H"], int(self.sign.value),
                        self.protocol.value, vals["modes"])

    def _sync_sliders(self, p: C.Params):
        self._syncing = True
        try:
            for slider, v in ((self.beta_slider, p.beta), (self.tau_slider, p.tau)):
                if v > 0:
                    slider.value = min(max(math.log10(v), slider.start), slider.end)
                else:
                    slider.value = slider.start
            self.H_slider.value = min(p.H, self.H_slider.end)
        finally:
            self._syncing = False

    def _changed(self, keys: set):
        try:
            p = self._read()
        except C.FieldError:
            self._set_status("nothing computed: fix the fields marked in red", error=True)
            return
        old, self.p = self.p, p
        self._sync_sliders(p)
        self._push(self._move_marker)  # a Bokeh model: changed under the document lock
        self.request_jump()
        if not self._started:
            return  # the first jump starts them
        if (old.H, old.sign, old.modes) != (p.H, p.sign, p.modes) or self.phase is None:
            self.request_phase()
        if (old.beta, old.H, old.sign, old.modes) != (p.beta, p.H, p.sign, p.modes) \
                or self.eff is None:
            self.request_efficiency()

    def select(self, beta: float, tau: float):
        """Make (beta, tau) the current point (a click on the phase diagram)."""
        self._syncing = True
        try:
            self.fields["beta"].value = f"{beta:.4g}"
            self.fields["tau"].value = f"{tau:.4g}"
        finally:
            self._syncing = False
        self._changed({"beta", "tau"})

    def _set_status(self, text, error=False):
        style = "color:#b00020" if error else "color:#333"
        self.status.object = _span("lamsa-status-text", text, style)

    def _error(self, key, message):
        """The message next to field ``key`` ('' clears it)."""
        self.errors[key].object = _span(f"lamsa-error-{key}", message)

    def _field_error(self, key, message, kind=None):
        if key in self.errors:
            self._error(key, message)
        self._set_status(message, error=True)
        if kind == "rod":
            self.rod_status.object = f'<span style="color:#b00020">{html.escape(message)}</span>'

    def _status_error(self, kind, message):
        if kind == "rod":
            self.rod_status.object = f'<span style="color:#b00020">{html.escape(message)}</span>'
        elif kind == "device":
            self.device_status.object = _span("lamsa-device-status-text", message,
                                              "color:#b00020")
        elif kind == "phase":
            self.phase_status.object = html.escape(f"phase diagram: {message}")
        elif kind == "eff":
            self.eff_status.object = html.escape(f"efficiency: {message}")
        else:
            self._set_status(message, error=True)

    # ------------------------------------------------------------------ phase diagram
    def _build_phase(self):
        # drawn over (log10 beta, log10 tau) on linear axes with decade ticks: the image glyph
        # then maps each cell of the log-spaced grid exactly
        f = PHASE_FRAME
        lb = tuple(math.log10(v) for v in C.BETA_RANGE)
        lt = tuple(math.log10(v) for v in C.TAU_RANGE)
        fig = figure(x_range=lb, y_range=lt, frame_width=f["width"], frame_height=f["height"],
                     min_border_left=f["left"], min_border_top=f["top"], min_border_right=90,
                     tools="pan,wheel_zoom,reset", toolbar_location="below",
                     title="phase diagram at the current H (exponential release)",
                     name="phase")
        for axis, (lo, hi) in ((fig.xaxis, lb), (fig.yaxis, lt)):
            decades = list(range(math.floor(lo), math.ceil(hi) + 1))
            axis.ticker = FixedTicker(ticks=decades, minor_ticks=[
                d + math.log10(k) for d in decades for k in range(2, 10)])
            axis.formatter = CustomJSTickFormatter(code="return String(+(10 ** tick).toPrecision(1))")
        fig.xaxis.axis_label = "β"
        fig.yaxis.axis_label = "τ"
        fig.background_fill_color = "#d9d9d9"
        self.phase_mapper = LinearColorMapper(palette="Viridis256", nan_color=(0, 0, 0, 0))
        self.phase_src = ColumnDataSource({"image": [np.full((2, 2), np.nan)], "x": [lb[0]],
                                           "y": [lt[0]], "dw": [lb[1] - lb[0]],
                                           "dh": [lt[1] - lt[0]]})
        fig.image(image="image", x="x", y="y", dw="dw", dh="dh", source=self.phase_src,
                  color_mapper=self.phase_mapper)
        self.phase_bar = ColorBar(color_mapper=self.phase_mapper, width=10, title="T_jump")
        fig.add_layout(self.phase_bar, "right")
        bb, bt = C.boundary_line()
        fig.line(np.log10(bb), np.log10(bt), line_dash="dashed", line_color="white",
                 line_width=2, legend_label="τ = 24β/π³ (asymptotic boundary)")
        fig.legend.location = "bottom_right"
        fig.legend.background_fill_alpha = 0.6
        self.marker_src = ColumnDataSource({})
        self._move_marker()
        fig.scatter("x", "y", source=self.marker_src, marker="circle_cross", size=16,
                    fill_alpha=0, line_color="red", line_width=2, name="current-point")
        fig.add_layout(Label(x=8, y=8, x_units="screen", y_units="screen", text_font_size="11px",
                             text="grey: does not jump; click to select a point"))
        fig.on_event(Tap, self._on_tap)
        self.phase_fig = fig
        self.phase_status = pn.pane.HTML(_span("lamsa-phase-status-text", "waiting for the jump"),
                                         styles={"font-size": "12px"})

    def _on_tap(self, event):
        if event.x is None or event.y is None:
            return
        self.select(10 ** float(event.x), 10 ** float(event.y))

    def _move_marker(self):
        b, t = self.p.beta, max(self.p.tau, C.TAU_RANGE[0])
        self.marker_src.data = {"x": [math.log10(b)], "y": [math.log10(t)], "beta": [self.p.beta],
                                "tau": [self.p.tau]}

    def request_phase(self):
        p = self.p
        self.phase_status.object = _span("lamsa-phase-status-text",
                                         f"phase diagram at H = {p.H:g}: computing "
                                         f"{C.PHASE_COARSE} × {C.PHASE_COARSE}...")
        self._submit("phase", self._phase_job, p.H, p.sign, p.modes)

    def _phase_job(self, gen, H, sign, modes):

        for n in (C.PHASE_COARSE, C.PHASE_FINE):
            if not self._current("phase", gen):
                return
            ds, dt = _cached_phase(H, sign, modes, n)
            self._push(partial(self._show_phase, gen, ds, n, dt, H))

    def _show_phase(self, gen, ds, n, seconds, H):
        if not self._current("phase", gen):
            return
        self.phase, self.phase_n = ds, n
        self._draw_phase()
        more = "; refining to %d × %d..." % (C.PHASE_FINE, C.PHASE_FINE) \
            if n < C.PHASE_FINE else ""
        self.phase_status.object = _span("lamsa-phase-status-text",
                                         f"phase diagram at H = {H:g}: {n} × {n} in "
                                         f"{seconds:.2f} s{more}")

    def _draw_phase(self):
        if self.phase is None:
            return
        var = _COLOUR_BY[self.colour_by.value]
        sl = self.phase.isel(damping=0)
        beta, tau = sl["beta"].values, sl["tau"].values
        img = np.where(sl["jumped"].values, sl[var].values, np.nan).T  # rows: tau
        lb, lt = np.log10(beta), np.log10(tau)  # cell centres of a uniform log grid
        hb, ht = 0.5 * (lb[1] - lb[0]), 0.5 * (lt[1] - lt[0])
        x0, x1, y0, y1 = lb[0] - hb, lb[-1] + hb, lt[0] - ht, lt[-1] + ht
        finite = img[np.isfinite(img)]
        if finite.size:
            self.phase_mapper.low, self.phase_mapper.high = float(finite.min()), float(finite.max())
        self.phase_bar.title = self.colour_by.value
        self.phase_src.data = {"image": [img], "x": [x0], "y": [y0], "dw": [x1 - x0],
                               "dh": [y1 - y0]}

    # ------------------------------------------------------------------ the jump
    def _build_jump(self):
        opts = dict(frame_width=380, frame_height=220, tools="pan,wheel_zoom,reset",
                    toolbar_location="below")
        self.R_src = ColumnDataSource({"T": [], "R": []})
        self.lift_src = ColumnDataSource({"T": [], "R": []})
        fR = figure(title="end reaction R(T) up to lift-off", **opts)
        fR.line("T", "R", source=self.R_src, line_width=2, color="#1f4e79")
        fR.scatter("T", "R", source=self.lift_src, size=10, color="#c0392b",
                   legend_label="lift-off")
        fR.add_layout(Span(location=0, dimension="width", line_color="#777", line_width=1))
        self.t_span_R = Span(location=0, dimension="height", line_color="#999", line_dash="dotted")
        fR.add_layout(self.t_span_R)
        fR.xaxis.axis_label, fR.yaxis.axis_label = "T", "R"
        fR.legend.location = "top_right"
        self.R_fig = fR
        self.Z_src = ColumnDataSource({"X": [], "Z": []})
        self.Z0_src = ColumnDataSource({"X": [], "Z": []})
        self.Zl_src = ColumnDataSource({"X": [], "Z": []})
        fZ = figure(title="shape Z(X, T)", y_range=Range1d(-0.1, 0.1), **opts)
        fZ.line("X", "Z", source=self.Z0_src, color="#aaaaaa", line_dash="dashed",
                legend_label="latched (T = 0)")
        fZ.line("X", "Z", source=self.Zl_src, color="#c0392b", line_dash="dotted",
                legend_label="at lift-off")
        fZ.line("X", "Z", source=self.Z_src, color="#1b7837", line_width=2.5,
                legend_label="at time T")
        fZ.add_layout(Span(location=0, dimension="width", line_color="#777", line_width=1))
        fZ.xaxis.axis_label, fZ.yaxis.axis_label = "X", "Z"
        fZ.legend.location = "bottom_center"
        fZ.legend.label_text_font_size = "10px"
        self.Z_fig = fZ
        self.V_src = ColumnDataSource({"T": [], "V": []})
        self.Vl_src = ColumnDataSource({"T": [], "V": []})
        fV = figure(title="centre-of-mass velocity V(T)", **opts)
        fV.line("T", "V", source=self.V_src, line_width=2, color="#7d3c98")
        fV.scatter("T", "V", source=self.Vl_src, size=10, color="#c0392b",
                   legend_label="take-off velocity")
        self.t_span_V = Span(location=0, dimension="height", line_color="#999",
                             line_dash="dotted")
        fV.add_layout(self.t_span_V)
        fV.xaxis.axis_label, fV.yaxis.axis_label = "T", "V"
        fV.legend.location = "top_left"
        self.V_fig = fV
        self.player = pn.widgets.Player(name="time", start=0, end=C.N_FRAMES - 1,
                                        value=C.N_FRAMES - 1, interval=60, loop_policy="once",
                                        show_loop_controls=False, width=380, show_value=False)
        self.frame_label = pn.pane.HTML("", styles={"font-size": "12px"})
        self.player.param.watch(lambda e: self._push(self._draw_frame), "value")
        self.jump_title = pn.pane.HTML("", css_classes=["lamsa-jump-title"],
                                       styles={"font-size": "14px"})

    def request_jump(self):
        self._set_status(f"solving β = {self.p.beta:g}, τ = {self.p.tau:g}, H = {self.p.H:g}...")
        self._submit("jump", self._jump_job, self.p)

    def _jump_job(self, gen, p):
        view = C.solve_jump(p)
        self._push(partial(self._show_jump, gen, view))

    def _show_jump(self, gen, view: C.JumpView):
        if not self._current("jump", gen):
            return
        self.view = view
        r = view.record
        keep = view.T <= (view.t_jump if view.jumped else view.t_end) + 1e-15
        self.R_src.data = {"T": view.T[keep], "R": view.R[keep]}
        self.V_src.data = {"T": view.T[keep], "V": view.V[keep]}
        if view.jumped:
            self.lift_src.data = {"T": [view.t_jump], "R": [0.0]}
            self.Vl_src.data = {"T": [view.t_jump], "V": [r["takeoff_velocity"]]}
            title = (f"jumps at T_jump = {view.t_jump:.6g}, take-off velocity "
                     f"{r['takeoff_velocity']:.4g}, efficiency {r['efficiency_percent']:.4g} %")
        else:
            self.lift_src.data = {"T": [], "R": []}
            self.Vl_src.data = {"T": [], "V": []}
            title = "does not jump: R(T) stays above zero"
        if not r["certified"]:
            title += f" (NOT certified: {r['message']})"
        self.jump_title.object = _span("lamsa-jump-title-text", title, "font-weight:bold")
        self.Z0_src.data = {"X": view.X, "Z": view.Z[0]}
        self.Zl_src.data = {"X": view.X, "Z": view.Z[-1]} if view.jumped else {"X": [], "Z": []}
        lo, hi = float(np.min(view.Z)), float(np.max(view.Z))
        pad = 0.08 * max(hi - lo, 1e-12)
        self.Z_fig.y_range.start, self.Z_fig.y_range.end = lo - pad, hi + pad
        self.player.end = len(view.frame_T) - 1
        self.player.value = len(view.frame_T) - 1
        self._draw_frame()
        self._draw_numbers()
        self._set_status(f"solved in {view.seconds * 1e3:.0f} ms")
        if not self._started:
            self._started = True
            self.request_phase()
            self.request_efficiency()
        if self.eff is not None:
            self.eff_now.location = max(view.params.tau, C.TAU_RANGE[0])

    def _draw_frame(self):
        v = self.view
        if v is None:
            return
        i = int(min(max(self.player.value, 0), len(v.frame_T) - 1))
        t = float(v.frame_T[i])
        self.Z_src.data = {"X": v.X, "Z": v.Z[i]}
        self.t_span_R.location = t
        self.t_span_V.location = t
        self.frame_label.object = f"T = {t:.4g} (frame {i + 1} of {len(v.frame_T)})"

    # ------------------------------------------------------------------ efficiency vs tau
    def _build_efficiency(self):
        fig = figure(x_axis_type="log", frame_width=420, frame_height=220, x_range=C.TAU_RANGE,
                     title="efficiency against τ at the current β, H (exponential release)",
                     tools="pan,wheel_zoom,reset", toolbar_location="below")
        self.eff_src = ColumnDataSource({"tau": [], "eff": []})
        self.pess_src = ColumnDataSource({"tau": [], "eff": []})
        self.pred_src = ColumnDataSource({"tau": [], "y0": [], "y1": []})
        fig.line("tau", "eff", source=self.eff_src, color="#8c510a", line_width=2)
        fig.segment("tau", "y0", "tau", "y1", source=self.pred_src, color="#2166ac",
                    line_dash="dashed", legend_label="pessimal τ predicted (SI eq:pessimal)")
        fig.scatter("tau", "eff", source=self.pess_src, size=8, color="#c0392b",
                    legend_label="pessimal τ found (local minima)")
        self.eff_now = Span(location=max(self.p.tau, C.TAU_RANGE[0]), dimension="height",
                            line_color="black")
        fig.add_layout(self.eff_now)
        fig.xaxis.axis_label, fig.yaxis.axis_label = "τ", "efficiency [%]"
        fig.legend.location = "top_right"
        fig.legend.label_text_font_size = "10px"
        self.eff_fig = fig
        self.eff_status = pn.pane.HTML("", styles={"font-size": "12px"})

    def request_efficiency(self):
        p = self.p
        self.eff_status.object = f"efficiency at β = {p.beta:g}, H = {p.H:g}: computing..."
        self._submit("eff", self._eff_job, p.beta, p.H, p.sign, p.modes)

    def _eff_job(self, gen, beta, H, sign, modes):
        import time

        t0 = time.perf_counter()
        ev = C.efficiency_view(beta, H, sign, modes)
        self._push(partial(self._show_eff, gen, ev, time.perf_counter() - t0))

    def _show_eff(self, gen, ev: C.EfficiencyView, seconds):
        if not self._current("eff", gen):
            return
        self.eff = ev
        self.eff_src.data = {"tau": ev.line_tau, "eff": ev.line_eff}
        self.pess_src.data = {"tau": [t for t, _ in ev.found], "eff": [e for _, e in ev.found]}
        top = float(np.nanmax(ev.efficiency_percent)) if ev.efficiency_percent.size else 1.0
        self.pred_src.data = {"tau": list(ev.predicted), "y0": [0.0] * len(ev.predicted),
                              "y1": [top] * len(ev.predicted)}
        self.eff_now.location = max(self.p.tau, C.TAU_RANGE[0])
        note = f" ({ev.message})" if ev.message else ""
        self.eff_status.object = html.escape(
            f"efficiency at β = {ev.beta:g}, H = {ev.H:g}: {ev.tau.size} points in {seconds:.1f} s, "
            f"{len(ev.found)} local minima found, {len(ev.predicted)} predicted{note}")

    # ------------------------------------------------------------------ the rod
    def _build_rod(self):
        self.rod_K = pn.widgets.TextInput(name="K = l|κ0| (0 < K < 2π)", value="1", width=130,
                                          css_classes=["lamsa-K-input"])
        lo, hi = C.SEGMENTS_RANGE
        self.rod_N = pn.widgets.TextInput(name=f"segments N (even, {lo}..{hi})", value="32",
                                          width=130, css_classes=["lamsa-N-input"])
        self.errors["K"] = pn.pane.HTML("", width=120, styles=_ERR_STYLE)
        self.errors["N"] = pn.pane.HTML("", width=120, styles=_ERR_STYLE)
        self.rod_button = pn.widgets.Button(name="Run the non-linear rod", button_type="primary",
                                            css_classes=["lamsa-rod-button"])
        self.rod_button.on_click(lambda e: self.request_rod())
        self.rod_status = pn.pane.HTML("The fully non-linear rod (a deep arch) at the current "
                                       "point, on request.", styles={"font-size": "12px"})
        fig = figure(frame_width=420, frame_height=220, title="non-linear rod vs linear shell",
                     tools="pan,wheel_zoom,reset", toolbar_location="below")
        self.rod_srcs = {k: ColumnDataSource({"x": [], "z": []})
                         for k in ("rod0", "rodl", "lin0", "linl")}
        fig.line("x", "z", source=self.rod_srcs["lin0"], color="#aaaaaa", line_width=2,
                 legend_label="linear, latched")
        fig.line("x", "z", source=self.rod_srcs["rod0"], color="#555555", line_dash="dashed",
                 legend_label="rod, latched")
        fig.line("x", "z", source=self.rod_srcs["linl"], color="#f4a582", line_width=2,
                 legend_label="linear, at lift-off")
        fig.line("x", "z", source=self.rod_srcs["rodl"], color="#b2182b", line_dash="dashed",
                 legend_label="rod, at lift-off")
        fig.xaxis.axis_label, fig.yaxis.axis_label = "x/l", "z/(l² |κ0|)"
        fig.legend.label_text_font_size = "10px"
        fig.legend.location = "bottom_center"
        self.rod_fig = fig
        self.rod_numbers = pn.pane.HTML("", css_classes=["lamsa-rod-numbers"])

    def request_rod(self):
        bad = False
        try:
            K = C.parse_curvature(self.rod_K.value)
            self._error("K", "")
        except C.FieldError as exc:
            self._error("K", str(exc))
            bad = True
        try:
            N = C.parse_segments(self.rod_N.value)
            if self.view is not None and (C.ROD_TAU_RANGE[0] <= self.view.params.tau
                                          <= C.ROD_TAU_RANGE[1]):
                C.check_rod_cost(N, self.view.params.tau)  # before the job: at once
            self._error("N", "")
        except C.FieldError as exc:
            self._error("N", str(exc))
            bad = True
        if bad or self.view is None:
            self.rod_status.object = "not run: fix the fields marked in red" if bad else \
                "wait for the jump to be solved first"
            return
        self.rod_status.object = f"running the rod: K = {K:g}, N = {N}..."
        self._submit("rod", self._rod_job, K, N, self.view)

    def _rod_job(self, gen, K, N, view):
        rv = C.rod_view(K, view, N)
        self._push(partial(self._show_rod, gen, rv))

    def _show_rod(self, gen, rv: C.RodView):
        if not self._current("rod", gen):
            return
        self.rod = rv
        s = self.rod_srcs
        s["rod0"].data = {"x": rv.latched_x, "z": rv.latched_Z}
        s["rodl"].data = {"x": rv.liftoff_x, "z": rv.liftoff_Z}
        s["lin0"].data = {"x": rv.linear_X, "z": rv.linear_Z0}
        s["linl"].data = {"x": rv.linear_X, "z": rv.linear_Z_liftoff}
        rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{_fmt(v)}</td></tr>"
                       for k, v in rv.record.items())
        rows += "".join(f"<tr><th>linear {html.escape(k)}</th><td>{_fmt(v)}</td></tr>"
                        for k, v in rv.linear.items())
        self.rod_numbers.object = _TABLE_STYLE + f'<table class="lamsa-table">{rows}</table>'
        self.rod_status.object = html.escape(f"rod: {rv.record['message']}")

    # ------------------------------------------------------------------ numbers, downloads
    def _build_numbers(self):
        self.numbers = pn.pane.HTML("", css_classes=["lamsa-numbers"], width=330)
        self.command = pn.widgets.TextAreaInput(name="the same on the command line", value="",
                                                width=320, height=70, disabled=True,
                                                css_classes=["lamsa-command"])
        self.copy_button = pn.widgets.Button(name="Copy the command", width=150,
                                             css_classes=["lamsa-copy"])
        self.copy_button.js_on_click(args={"cmd": self.command}, code="""
const text = cmd.value;
if (navigator.clipboard && window.isSecureContext) {
  navigator.clipboard.writeText(text);
} else {
  const ta = document.createElement('textarea');
  ta.value = text; document.body.appendChild(ta); ta.select();
  document.execCommand('copy'); ta.remove();
}
""")
        self.downloads = [
            pn.widgets.FileDownload(callback=self._dl_netcdf, filename="lamsa-explore.nc",
                                    label="data (netCDF)", width=150),
            pn.widgets.FileDownload(callback=self._dl_csv, filename="lamsa-explore.csv",
                                    label="R, V (CSV)", width=150),
            pn.widgets.FileDownload(callback=partial(self._dl_fig, "png"),
                                    filename="lamsa-explore.png", label="figure (PNG)", width=150),
            pn.widgets.FileDownload(callback=partial(self._dl_fig, "svg"),
                                    filename="lamsa-explore.svg", label="figure (SVG)", width=150),
        ]

    def _draw_numbers(self):
        v = self.view
        rows = "".join(
            f'<tr><th>{html.escape(k)}</th><td data-key="{html.escape(k)}">{_fmt(val)}</td></tr>'
            for k, val in v.record.items())
        self.numbers.object = _TABLE_STYLE + f'<table class="lamsa-table">{rows}</table>'
        self.command.value = C.command_line(v.params)

    def _dl_bytes(self, data: bytes):
        import io

        return io.BytesIO(data)

    def _dl_netcdf(self):
        if self.view is None:  # nothing solved yet: an empty file, not an error
            return self._dl_bytes(b"")
        return self._dl_bytes(C.netcdf_bytes(C.to_dataset(self.view, self.phase, self.eff)))

    def _dl_csv(self):
        import io

        if self.view is None:
            return io.StringIO("")
        return io.StringIO(C.traces_csv(self.view))

    def _dl_fig(self, fmt):
        if self.view is None:
            return self._dl_bytes(b"")
        return self._dl_bytes(C.figure_bytes(self.view, self.phase, self.eff, fmt))


    # ------------------------------------------------------------------ the device (SI)
    def _build_device(self):
        """The device panel: SI inputs -> lamsa.Device -> groups in the fields, SI answers."""
        self.device_ok = C.device_available()
        self.dev = {}
        if not self.device_ok:
            return
        from lamsa.materials import material_names

        self.dev_material = pn.widgets.Select(name="material", width=150,
                                              options=material_names() + [C.CUSTOM_MATERIAL],
                                              value="PET")
        for key, label, value in C.DEVICE_FIELDS:
            self.dev[key] = pn.widgets.TextInput(name=label, value=value, width=150,
                                                 css_classes=[f"lamsa-device-{key}"])
        self.device_button = pn.widgets.Button(name="Use this device", button_type="primary",
                                               css_classes=["lamsa-device-button"])
        self.device_button.on_click(lambda e: self.request_device())
        self.device_status = pn.pane.HTML(_span(
            "lamsa-device-status-text", "fills β, τ (and K of the rod) from a strip; "
            "H is the damping field's"), styles={"font-size": "12px"}, width=320)
        self.device_numbers = pn.pane.HTML("", width=320, css_classes=["lamsa-device-numbers"])
        self.device_groups = None

    def request_device(self):
        fields = {k: w.value for k, w in self.dev.items()}
        fields["material"] = self.dev_material.value
        try:
            H = C.parse_damping(self.fields["H"].value)
        except C.FieldError as exc:
            self._error("H", str(exc))
            return
        self.device_status.object = _span("lamsa-device-status-text", "solving the device...")
        self._submit("device", self._device_job, fields, H)

    def _device_job(self, gen, fields, H):
        dv = C.device_view(fields, H, self.protocol.value)
        self._push(partial(self._show_device, gen, dv))

    def _show_device(self, gen, dv):
        if not self._current("device", gen):
            return
        g = dv["groups"]
        self.device_groups = (g["beta"], g["tau"])
        self._syncing = True
        try:
            self.fields["beta"].value = repr(float(g["beta"]))
            self.fields["tau"].value = repr(float(g["tau"]))
            self.rod_K.value = f"{g['curvature_length']:.4g}"
        finally:
            self._syncing = False
        self._changed({"beta", "tau"})
        rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
                       for k, v in dv["rows"])
        self.device_numbers.object = _TABLE_STYLE + f'<table class="lamsa-table">{rows}</table>'
        self.device_status.object = _span(
            "lamsa-device-status-text", f"β = {g['beta']:.6g}, τ = {g['tau']:.6g}, "
            f"K = {g['curvature_length']:.4g} set from the device (linear model)")

    # ------------------------------------------------------------------ layout
    def _layout(self):
        f = self.fields
        e = self.errors
        controls = pn.Column(
            pn.pane.HTML("<b>Controls</b>"),
            self.beta_slider, pn.Row(f["beta"], e["beta"]),
            self.tau_slider, pn.Row(f["tau"], e["tau"]),
            self.H_slider, pn.Row(f["H"], e["H"]),
            pn.Row(self.protocol, self.sign),
            pn.Row(f["modes"], e["modes"]),
            self.status,
            pn.layout.Divider(),
            pn.pane.HTML("<b>Numbers</b> (the keys of <code>lamsa jump --json</code>)"),
            self.numbers,
            self.command, self.copy_button,
            pn.pane.HTML("<b>Downloads</b>"),
            pn.Row(*self.downloads[:2]), pn.Row(*self.downloads[2:]),
            width=350,
        )
        if self.device_ok:
            d = self.dev
            controls.extend([
                pn.layout.Divider(),
                pn.pane.HTML("<b>Your device</b> (SI units, <code>lamsa.Device</code>)"),
                pn.Row(self.dev_material, d["length"]), pn.Row(d["width"], d["thickness"]),
                pn.Row(d["radius_of_curvature"], d["release_time"]),
                pn.Row(d["modulus"], d["density"]),
                self.device_button, self.device_status, self.device_numbers,
            ])
        phase = pn.Column(pn.pane.Bokeh(self.phase_fig), self.colour_by, self.phase_status)
        jump = pn.Column(self.jump_title, pn.Row(pn.pane.Bokeh(self.R_fig),
                                                 pn.pane.Bokeh(self.V_fig)),
                         pn.Row(pn.Column(pn.pane.Bokeh(self.Z_fig), self.player,
                                          self.frame_label)))
        eff = pn.Column(pn.pane.Bokeh(self.eff_fig), self.eff_status)
        rod = pn.Column(pn.Row(self.rod_K, self.errors["K"], self.rod_N, self.errors["N"]),
                        self.rod_button, self.rod_status, pn.pane.Bokeh(self.rod_fig),
                        self.rod_numbers)
        main = pn.Column(
            pn.pane.Markdown(_INTRO, width=1100),
            pn.Row(phase, pn.Column(pn.pane.HTML("<b>The jump</b>"), jump)),
            pn.Row(pn.Column(pn.pane.HTML("<b>Efficiency against release time</b>"), eff),
                   pn.Column(pn.pane.HTML("<b>The non-linear rod</b>"), rod)),
        )
        return pn.Row(controls, main, name="lamsa explore")


# ----------------------------------------------------------------------------- caching
_PHASE_CACHE: dict = {}
_PHASE_CACHE_SIZE = 16
_PHASE_LOCK = threading.Lock()


def _cached_phase(H, sign, modes, n):
    """(slice, seconds it took), shared by every session (at most _PHASE_CACHE_SIZE kept)."""
    import time

    key = (float(H), int(sign), str(modes), int(n))
    with _PHASE_LOCK:
        hit = _PHASE_CACHE.get(key)
    if hit is None:
        t0 = time.perf_counter()
        hit = (C.phase_slice(H, sign, modes, n), time.perf_counter() - t0)
        with _PHASE_LOCK:
            _PHASE_CACHE[key] = hit
            while len(_PHASE_CACHE) > _PHASE_CACHE_SIZE:
                _PHASE_CACHE.pop(next(iter(_PHASE_CACHE)))
    return hit


def create_app():
    """A fresh page for one browser session (what the server serves at /)."""
    pn.extension()
    ex = Explorer()
    pn.state.on_session_destroyed(lambda ctx: ex.close())
    return ex.layout
