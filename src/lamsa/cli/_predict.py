"""``lamsa predict``: a physical device (TOML or flags) -> the jump in SI units (issue 19)."""

from __future__ import annotations

import os
import sys

from . import _limits as L
from ._common import UserError, add_output, print_json, real, write_file

#: flag name (without --) -> device field; every field has a flag of the same name
FLAG_FIELDS = {
    "length": "length", "width": "width", "thickness": "thickness",
    "radius": "radius_of_curvature", "curvature": "curvature", "rise": "rise",
    "material": "material", "modulus": "modulus", "density": "density",
    "release-time": "release_time", "protocol": "protocol", "gravity": "gravity",
    "damping": "damping", "drag-coefficient": "drag_coefficient", "decay-rate": "decay_rate",
}
PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def register(sub) -> None:
    p = sub.add_parser(
        "predict", help="the jump of a physical strip in SI units, model chosen, with uncertainty",
        description="Predict the jump of a physical device (a TOML file, flags, or both: a flag "
        "overrides the file) in SI units: groups, model choice and why, lift-off time, take-off "
        "velocity, height, efficiency, stored energy, latch force, peak power; Monte Carlo "
        "uncertainty with ± inputs or --samples.  Fields: docs/device.md.")
    p.add_argument("device", nargs="?", default=None, metavar="DEVICE.toml",
                   help="device file ([strip], [latch], [environment])")
    for flag, name in FLAG_FIELDS.items():
        extra = ["--radius-of-curvature"] if flag == "radius" else []
        p.add_argument(f"--{flag}", *extra, dest=name, default=None, metavar="VALUE",
                       help=f"device field {name} (a string with units, e.g. '5cm'; "
                            f"'4 ± 0.3 GPa' carries an uncertainty)")
    p.add_argument("--model", default="auto", choices=("auto", "linear", "nonlinear"),
                   help="auto (default): linear where its documented error is < 1 %%, "
                        "else the non-linear rod")
    p.add_argument("--samples", default=None,
                   help="Monte Carlo samples (default 1000 when an input carries ±, else 0)")
    p.add_argument("--seed", default="0", help="seed of the Monte Carlo draws (default 0)")
    add_output(p, "--plot", dest="plot", default=None, metavar="FILE",
               suffixes=PLOT_SUFFIXES,
               help="histograms of t_jump, height and efficiency (.png, .pdf, .svg)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--max-cost", type=real(1.0, L.PREDICT_COST_CEILING_S),
                   default=L.PREDICT_COST_MAX_S, metavar="SECONDS",
                   help="modelled CPU seconds the non-linear rod's prediction may take, a worst "
                        "case (every N of its resolution ladder and every Monte Carlo sample "
                        f"with no lift-off; default {L.PREDICT_COST_MAX_S:g}): a larger run is "
                        "refused before any solve (docs/limits.md)")
    # its own progress bars (the rod's resolution ladder, the Monte Carlo), no spinner beside
    p.set_defaults(func=run, _own_progress=True)


def _int(name: str, text, lo: int, hi: int | None = None) -> int:
    try:
        v = int(str(text).strip())
    except ValueError:
        raise UserError(f"--{name} must be an integer >= {lo}, got {text!r}") from None
    if v < lo or (hi is not None and v > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise UserError(f"--{name} must be an integer {rng}, got {v}")
    return v


def _validate(args) -> tuple[int | None, int]:
    samples = None if args.samples is None else _int("samples", args.samples, 0)
    seed = _int("seed", args.seed, 0, 2**63 - 1)
    if args.plot is not None:
        if not args.plot.lower().endswith(PLOT_SUFFIXES):
            raise UserError(f"--plot must end in {', '.join(PLOT_SUFFIXES)}, got {args.plot!r}")
        folder = os.path.dirname(os.path.abspath(args.plot))
        if not os.path.isdir(folder):
            raise UserError(f"--plot: folder {folder!r} does not exist")
    if args.device is not None and not os.path.isfile(args.device):
        raise UserError(f"device file {args.device!r} not found")
    return samples, seed


def build_device(args):
    """The :class:`lamsa.device.Device` of the file and flags (flags override)."""
    from lamsa.device import Device, DeviceError

    flags = {name: getattr(args, name) for name in FLAG_FIELDS.values()
             if getattr(args, name, None) is not None}
    try:
        if args.device is not None:
            return Device.from_toml(args.device, **flags)
        return Device(**flags)
    except DeviceError as exc:
        raise UserError(str(exc)) from None


def run(args) -> int:
    samples, seed = _validate(args)
    from lamsa.device import MAX_SAMPLES, DeviceError

    if samples is not None and samples > MAX_SAMPLES:
        raise UserError(f"--samples must be an integer in [0, {MAX_SAMPLES}] "
                        f"(MAX_SAMPLES, docs/limits.md), got {samples}")
    if args.plot is not None and samples == 0:
        raise UserError("--plot needs Monte Carlo samples: give --samples N (N >= 2) or an "
                        "input with ±")
    device = build_device(args)
    if args.plot is not None and samples is None and not device.has_uncertainty:
        raise UserError("--plot needs Monte Carlo samples: give --samples N (N >= 2) or an "
                        "input with ±")
    from lamsa.uncertainty import check_predict_cost, predict_cost

    progress = not args.quiet and sys.stderr.isatty()
    try:
        check_predict_cost(predict_cost(device, args.model, samples or 0, seed),
                           args.max_cost, name="--max-cost")
        pred = device.predict(model=args.model, samples=samples or 0, seed=seed,
                              progress=progress)
    except DeviceError as exc:
        raise UserError(str(exc)) from None
    if args.plot is not None:
        from lamsa.plotting.uncertainty import save_histograms

        write_file(args.plot, lambda tmp: save_histograms(pred, tmp), overwrite=args.overwrite)
    if args.json:
        print_json(pred.to_dict())
        return 0
    print_table(pred)
    return 0


def _fmt(v, unit: str = "", digits: int = 4) -> str:
    if v is None:
        return "-"
    return f"{v:.{digits}g} {unit}".rstrip()


def print_table(pred) -> None:
    """The short, readable text table (SI units, groups, model and why)."""
    g = pred.groups
    print(f"groups: beta = {g['beta']:.4g}, tau = {g['tau']:.4g}, H = {g['damping']:.4g}, "
          f"K = l kappa0 = {g['curvature_length']:.4g}")
    print(f"model:  {pred.model} ({pred.model_reason})")
    rows = [("jumped", "yes" if pred.jumped else "no"),
            ("lift-off time", _fmt(pred.t_jump_s, "s")),
            ("take-off velocity", _fmt(pred.takeoff_velocity_m_s, "m/s")),
            ("jump height", _fmt(pred.jump_height_m, "m")),
            ("efficiency", _fmt(pred.efficiency_percent, "%")),
            ("stored energy", _fmt(pred.stored_energy_J, "J")),
            ("latch force", _fmt(pred.latch_force_N, "N")),
            ("peak power", _fmt(pred.peak_power_W, "W"))]
    keys = [None, "t_jump_s", "takeoff_velocity_m_s", "jump_height_m", "efficiency_percent",
            "stored_energy_J", "latch_force_N", "peak_power_W"]
    u = pred.uncertainty
    w = max(len(r[0]) for r in rows)
    for (label, val), key in zip(rows, keys):
        line = f"  {label:<{w}}  {val}"
        if u is not None and key is not None and u[key]["mean"] is not None:
            s = u[key]
            line = f"{line:<{w + 18}}  mean {s['mean']:.4g} ± {s['std']:.2g}, " \
                   f"90 % in [{s['p05']:.4g}, {s['p95']:.4g}]"
        print(line)
    if u is not None:
        print(f"  Monte Carlo: {u['samples']} samples (seed {u['seed']}), jump probability "
              f"{u['jump_probability']:.3g}")
    other = [m for m in ("linear", "nonlinear") if m in pred.predictions and m != pred.model]
    for m in other:
        p = pred.predictions[m]
        print(f"  ({m} model: t_jump {_fmt(p['t_jump_s'], 's')}, efficiency "
              f"{_fmt(p['efficiency_percent'], '%')}, height {_fmt(p['jump_height_m'], 'm')})")
    for msg in pred.warnings:
        print(f"warning: {msg}")
