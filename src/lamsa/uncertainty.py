"""Predictions for a :class:`lamsa.device.Device`: model choice, SI answers, Monte Carlo.

Beyond the paper (docs/device.md).  :func:`predict_device` runs the linear shell
(:func:`lamsa.core.shell.jump.jump`, SI eq:R; any other protocol through
:func:`lamsa.core.shell.protocols.jump_protocol`) and/or the non-linear rod
(:func:`lamsa.core.rod.nonlinear_jump` at the resolution its own error estimate asks
for), chooses between them (``auto``: the linear model where its documented error at
K is below 1 %), and converts to SI with the device's scales.  With ``±`` in the inputs
or ``samples`` > 0 the inputs are sampled (seeded normal draws, truncated at the physical
bounds) and pushed through the fast batch kernels: the column solver
(:func:`lamsa.core.shell.sweep_kernels.solve_column`) for the linear model, the sweep
layer's rod runner for the non-linear one.
"""

from __future__ import annotations

import math

import numpy as np

from lamsa.core.limits import check_real_scalar
from lamsa.device import (
    AUTO_TOLERANCE_PERCENT,
    MAX_SAMPLES,
    SIGN,
    DeviceError,
    Prediction,
    groups_si,
    linear_theory_error,
)

__all__ = ["predict_device", "predict_cost", "check_predict_cost", "linear_monte_carlo_cost",
           "linear_answer", "nonlinear_answer", "sample_inputs",
           "monte_carlo", "summarise", "OUTPUT_KEYS", "PEAK_POWER_POINTS"]

#: SI outputs summarised by the Monte Carlo (the top-level keys of the prediction)
OUTPUT_KEYS = ("t_jump_s", "takeoff_velocity_m_s", "jump_height_m", "efficiency_percent",
               "stored_energy_J", "latch_force_N", "peak_power_W")
#: samples of V(T) on [0, T_jump] for the peak power (then refined around the maximum):
#: the power peaks over ~tau or ~1/omega_1, resolved by thousands of points for any tau
#: the certified solver accepts; relative accuracy ~1e-6 after refinement (tested)
PEAK_POWER_POINTS = 4001

#: budget of R evaluations of the linear answer under a linear or cosine release
#: (lamsa.core.shell.protocols.jump_protocol's max_evals): its converged series has
#: 1e4-1e5 modes (31 573 at beta 10, tau 0.01), 0.6 us a mode per evaluation measured (load 2),
#: so one evaluation is ~10-60 ms; spent, the answer is "undetermined" (issue 17: a cosine
#: device at 100 001 modes took 192 s wall, 331 s CPU)
LINEAR_PROTOCOL_MAX_EVALS = 20_000
#: modelled CPU seconds per mode and evaluation of that series (measured 0.58 us; x1.7 for load)
PROTOCOL_EVAL_S_PER_MODE = 1.0e-6
#: K at and beyond which the unloaded arc closes on itself (K = 2 pi): no strip model applies
K_CLOSED = 2 * math.pi


# ---------------------------------------------------------------------- the linear model
def _peak_power_linear(velocity, t_jump: float, points: int = PEAK_POWER_POINTS,
                       fine: int = 401) -> float:
    """max over [0, T_jump] of d(V^2/2)/dT for V = ``velocity(T)`` (dimensionless)."""
    T = np.linspace(0.0, t_jump, points)
    V = velocity(T)
    P = V * np.gradient(V, T)
    i = int(np.argmax(P))
    lo, hi = T[max(i - 1, 0)], T[min(i + 1, T.size - 1)]
    Tf = np.linspace(lo, hi, fine)
    Vf = velocity(Tf)
    return float(max(np.max(Vf * np.gradient(Vf, Tf)), 0.0))


def linear_answer(groups: dict, scales: dict, protocol: str = "exponential",
                  profile=None) -> dict:
    """The linear shell's answer for the groups, in SI with the given scales (SI floats).

    Implements SI eq:R (lift-off), SI "Efficiency of jumping" and the ballistic height
    V^2/(2 g); scales: time t0, velocity kappa0 l^2/t0, force EI kappa0/l, energy
    EI kappa0^2 l, power EI kappa0^2 l/t0 (issue 19).  A non-uniform ``profile``
    (:class:`lamsa.core.shell.profiled.Profile`, beyond the paper, docs/profiled.md) is
    solved by the profiled linear model (exponential release only), the groups and scales
    being those of the mean strip.
    """
    from lamsa.core.shell.jump import jump
    from lamsa.core.shell.modal import com_velocity

    beta, tau, H = groups["beta"], groups["tau"], groups["damping"]
    K = groups["curvature_length"]
    if profile is not None and not profile.uniform:
        from lamsa.core.shell.profiled import profiled_jump, profiled_release

        if protocol != "exponential":
            raise DeviceError(f"a device with a [profile] is solved for the exponential "
                              f"release only, got latch.protocol = {protocol!r}")
        res = profiled_jump(beta, tau, H, SIGN, profile)
        if res.method == "galerkin":
            rel = profiled_release(beta, tau, H, SIGN, profile)
            velocity = rel.com_velocity
        else:
            # t = 1: V is the uniform strip's scaled by F0 (docs/profiled.md section 2)
            ratio = res.latch_force / (6.0 * SIGN + 5.0 / (8.0 * beta))

            def velocity(T):
                return ratio * com_velocity(T, beta, res.tau, H, SIGN, n_max=max(res.n_modes, 1))
    elif protocol == "exponential" or protocol == "step":
        res = jump(beta, 0.0 if protocol == "step" else tau, H, SIGN)

        def velocity(T):
            return com_velocity(T, beta, res.tau, H, SIGN, n_max=max(res.n_modes, 1))
    else:
        from lamsa.core.shell.protocols import com_velocity_protocol, jump_protocol

        res = jump_protocol(beta, tau, H, protocol, SIGN, max_evals=LINEAR_PROTOCOL_MAX_EVALS)

        def velocity(T):
            return com_velocity_protocol(T, beta, tau, H, protocol, SIGN, res.n_modes)
    g = scales["gravity"]
    out = {
        "model": "linear",
        "jumped": bool(res.jumped),
        "t_jump_s": res.t_jump * scales["time"] if res.jumped else None,
        "takeoff_velocity_m_s": res.takeoff_velocity * scales["velocity"] if res.jumped else None,
        "jump_height_m": 0.0,
        "efficiency_percent": float(res.efficiency_percent) if res.jumped else 0.0,
        "stored_energy_J": res.stored_energy * scales["energy"],
        "latch_force_N": -res.latch_force * scales["force"],
        "peak_power_W": None,
        "t_jump": res.t_jump if res.jumped else None,
        "takeoff_velocity": res.takeoff_velocity if res.jumped else None,
        "stored_energy": res.stored_energy,
        "latch_force": res.latch_force,
        "t_jump_error_s": res.t_jump_error * scales["time"] if res.jumped else None,
        "model_error_percent": linear_theory_error(K),
        "n_modes": res.n_modes,
        "certified": bool(res.certified),
        "status": int(res.status),
        "message": res.message,
    }
    if res.jumped:
        v = out["takeoff_velocity_m_s"]
        out["jump_height_m"] = v * v / (2.0 * g)
        try:
            out["peak_power_W"] = _peak_power_linear(velocity, res.t_jump) * scales["power"]
        except (ValueError, FloatingPointError):  # pragma: no cover - reported, not fatal
            out["peak_power_W"] = None
    return out


# ---------------------------------------------------------------------- the rod
def nonlinear_answer(groups: dict, scales: dict, protocol: str = "exponential",
                     rtol: float = AUTO_TOLERANCE_PERCENT / 100, *,
                     progress: bool = False) -> dict:
    """The non-linear rod's answer (beyond the paper, docs/nonlinear.md) in SI, at the
    resolution whose error estimate is below ``rtol`` (relative) in T_jump, V and the
    efficiency (:func:`lamsa.core.rod.resolved_jump`); ``progress``: a bar on stderr over
    the segment counts of its ladder."""
    from lamsa.core.rod import RESOLVED_SEGMENTS, resolved_jump

    K, beta, tau, H = (groups["curvature_length"], groups["beta"], groups["tau"],
                       groups["damping"])
    bar = None
    if progress:
        from lamsa.sweep import _Progress

        bar = _Progress(len(RESOLVED_SEGMENTS),
                        f"rod resolution ladder (N = {', '.join(map(str, RESOLVED_SEGMENTS))})")
    try:
        r = resolved_jump(K, beta, tau, H, protocol=protocol, rtol=rtol,
                          callback=None if bar is None else (lambda n: bar.advance()))
    finally:
        if bar is not None:
            bar.close()
    run = r.run
    l = scales["length"]
    t0 = scales["time"]
    # rod units: lengths l, time t0, forces EI/l^2, energies EI/l (docs/nonlinear.md)
    f_rod = scales["EI"] / l**2
    e_rod = scales["EI"] / l
    out = {
        "model": "nonlinear",
        "jumped": bool(run.jumped),
        "t_jump_s": run.t_jump * t0 if run.jumped else None,
        "takeoff_velocity_m_s": run.takeoff_velocity_rod * l / t0 if run.jumped else None,
        "jump_height_m": (run.jump_height_rod * l if run.jumped and
                          math.isfinite(run.jump_height_rod) else 0.0),
        "efficiency_percent": float(run.efficiency_percent) if run.jumped else 0.0,
        "stored_energy_J": run.stored_energy * e_rod,
        "latch_force_N": -run.latched.latch_force * f_rod,
        "peak_power_W": None,
        "t_jump": run.t_jump if run.jumped else None,
        "takeoff_velocity": run.takeoff_velocity if run.jumped else None,
        "n_segments": run.n_segments,
        "certified": bool(run.liftoff_certified),
        "status": int(run.status),
        "message": run.message,
    }
    e = r.error
    out["t_jump_error_s"] = e["t_jump"] * t0 if run.jumped else None
    out["takeoff_velocity_error_m_s"] = (e["takeoff_velocity"] * scales["velocity"]
                                         if run.jumped else None)
    out["efficiency_error_percent"] = e["efficiency_percent"] if run.jumped else None
    out["jump_height_error_m"] = e["jump_height"] * scales["height"] if run.jumped else None
    out["resolution_converged"] = bool(r.converged)
    out["segments_tried"] = list(r.segments_tried)
    out["error_estimate"] = r.method
    if run.jumped:
        out["peak_power_W"] = _peak_power_rod(run) * e_rod / t0
    return out


def _peak_power_rod(run) -> float:
    """max over the contact phase of d(V^2/2)/dT of the rod's centre of mass [EI/l / t0]
    (total mass 1 in rod units)."""
    n = np.searchsorted(run.times, run.t_jump)
    T = run.times[: max(n, 2)]
    V = run.series[: T.size, 2]
    if T.size < 3:
        return 0.0
    return float(max(np.max(V * np.gradient(V, T)), 0.0))


# ---------------------------------------------------------------------- model choice
def _choose(model: str, K: float, warnings: list) -> tuple[str, str]:
    err = linear_theory_error(K)
    if model == "linear":
        reason = "requested (--model linear)"
        if err > AUTO_TOLERANCE_PERCENT:
            warnings.append(f"At K = l kappa0 = {K:.3g} the linear theory is off by about "
                            f"{err:.2g} % (docs/nonlinear.md); --model auto would use the "
                            f"non-linear rod.")
        return "linear", reason
    if model == "nonlinear":
        return "nonlinear", "requested (--model nonlinear)"
    if model != "auto":
        raise DeviceError(f"model must be auto, linear or nonlinear, got {model!r}")
    if err < AUTO_TOLERANCE_PERCENT:
        return "linear", (f"auto: K = l kappa0 = {K:.3g}, where the documented error of the "
                          f"linear theory is {err:.2g} % < {AUTO_TOLERANCE_PERCENT:g} % "
                          f"(docs/nonlinear.md)")
    return "nonlinear", (f"auto: K = l kappa0 = {K:.3g}, where the linear theory is off by "
                         f"about {err:.2g} % (docs/nonlinear.md), above "
                         f"{AUTO_TOLERANCE_PERCENT:g} %: the non-linear rod, resolved to "
                         f"its own error estimate < {AUTO_TOLERANCE_PERCENT:g} %")


def _scales_si(device) -> dict:
    g = groups_si(**device.si())
    return {k: float(g[k]) for k in ("time", "velocity", "force", "energy", "power", "length",
                                     "gravity", "EI", "mu", "mass", "height")}


def _model_choice(device, model: str, samples: int, groups: dict, warnings: list):
    """(chosen model, reason) of :func:`predict_device` for the device's groups: the
    documented choice (:func:`_choose`), then the cases the rod cannot take (K >= 2 pi, a
    [profile]), which fall back to the linear model."""
    K = groups["curvature_length"]
    chosen, reason = _choose(model, K, warnings)
    if K >= K_CLOSED:
        warnings.append(f"K = l kappa0 = {K:.4g} >= 2 pi: the unloaded strip would close on "
                        f"itself; no strip model applies (the linear answer is shown only as "
                        f"a formal limit).")
        if chosen == "nonlinear":
            chosen, reason = "linear", (reason + "; the rod cannot represent K >= 2 pi, so the "
                                        "answers are the linear theory's (not to be trusted)")
    profile = getattr(device, "profile", None)
    if profile is not None and not profile.uniform:
        if samples > 0 or device.has_uncertainty:
            raise DeviceError("Monte Carlo of a device with a [profile] is not supported: "
                              "give the fields without ± and no --samples")
        if model == "nonlinear":
            raise DeviceError("a device with a [profile]: predict runs the profiled linear "
                              "model only (--model linear or auto); the profiled rod is "
                              "'lamsa nonlinear --thickness-profile ... --curvature-profile "
                              "...' or 'lamsa design --model nonlinear'")
        if chosen == "nonlinear":
            warnings.append(f"The device has a [profile]: the answers are the profiled linear "
                            f"model's, whose documented error at K = {K:.3g} is "
                            f"{linear_theory_error(K):.2g} % (for the uniform strip).")
            chosen, reason = "linear", reason + "; the [profile] is solved by the linear model"
    return chosen, reason


def _check_request(device, model: str, samples) -> int:
    if device.is_array:
        raise DeviceError("predict needs scalar fields (one device); arrays are accepted by "
                          "groups(), or give one value ± its uncertainty")
    if model not in ("auto", "linear", "nonlinear"):
        raise DeviceError(f"model must be auto, linear or nonlinear, got {model!r}")
    n = _check_samples(samples)
    if n == 1:  # (monte_carlo's own check, made before any solve)
        raise DeviceError("samples must be >= 2 for an uncertainty estimate")
    return n


def predict_cost(device, model: str = "auto", samples: int = 0, seed: int | None = 0) -> dict:
    """The modelled CPU seconds of :func:`predict_device` (beyond the paper; docs/limits.md),
    an upper bound computed before any solve.

    The rod's (``model`` nonlinear, or auto where it picks the rod): its resolution ladder
    (:func:`lamsa.core.rod_cost.resolved_cost`: every N of ``RESOLVED_SEGMENTS`` tried, each
    with the error estimate and the flight) plus the Monte Carlo (each of its samples, drawn
    as :func:`monte_carlo` draws them, a :func:`lamsa.core.rod_cost.run_cost` with the flight
    at its resolution: at most ``ROD_MC_SEGMENTS``), every contact phase to t_max = 5 + 20 tau
    and every flight to its cap.  The linear model's answer (milliseconds) is not costed;
    its Monte Carlo is (:func:`linear_monte_carlo_cost`: a column solve per distinct (tau, H),
    each ~35 s modelled at tau = 0), and so is the answer under a linear or cosine release
    (:func:`linear_protocol_cost`: its converged series has 1e4-1e5 modes).

    Returns ``{"seconds", "model", "ladder_s", "monte_carlo_s", "answer_s" (linear only), "samples", "segments",
    "mc_segments", "tau", "tau_max"}``.
    """
    from lamsa.core.rod_cost import RESOLVED_SEGMENTS, resolved_cost, run_cost

    samples = _check_request(device, model, samples)
    groups = device.groups()
    chosen, _ = _model_choice(device, model, samples, groups, [])
    tau = float(groups["tau"])
    out = {"seconds": 0.0, "model": chosen, "ladder_s": 0.0, "monte_carlo_s": 0.0,
           "samples": 0, "segments": list(RESOLVED_SEGMENTS),
           "mc_segments": ROD_MC_SEGMENTS, "tau": tau, "tau_max": tau}
    if chosen != "nonlinear":
        out["answer_s"] = linear_protocol_cost(groups, device.protocol)
        out["seconds"] = out["answer_s"]
        # the linear Monte Carlo: a column solve per distinct (tau, H) of the draws; at
        # tau = 0 each a filtered series of ~8 s CPU (fuzz finding, issue 17: 1000 default
        # samples of an uncertain damping ran for hours).  One device without ± drawn n times
        # is one deterministic answer (monte_carlo), not costed
        n = samples if samples > 0 else (DEFAULT_SAMPLES if device.has_uncertainty else 0)
        if n >= 2 and device.has_uncertainty:
            over, _ = sample_inputs(device, n, seed)
            g = groups_si(**(device.si(over) if over else device.si()))
            g = {k: np.broadcast_to(np.asarray(v, float), (n,)) for k, v in g.items()}
            out["monte_carlo_s"] = linear_monte_carlo_cost(g, device.protocol)
            out["samples"] = n
            out["tau_max"] = max(tau, float(np.max(g["tau"])))
            out["seconds"] += out["monte_carlo_s"]
        return out
    out["ladder_s"] = resolved_cost(tau)
    n = samples if samples > 0 else (DEFAULT_ROD_SAMPLES if device.has_uncertainty else 0)
    if n >= 2:
        over, _ = sample_inputs(device, n, seed)
        taus = np.broadcast_to(np.asarray(groups_si(**(device.si(over) if over
                                                        else device.si()))["tau"], float), (n,))
        # the samples run at min(N of the answer, ROD_MC_SEGMENTS): the dearer of the two
        # (N = 32 where the ladder stops there)
        mc_n = [m for m in RESOLVED_SEGMENTS if m <= ROD_MC_SEGMENTS] or [ROD_MC_SEGMENTS]
        uniq, counts = np.unique(taus, return_counts=True)
        out["monte_carlo_s"] = float(sum(
            int(c) * max(run_cost(m, float(t)) for m in mc_n) for t, c in zip(uniq, counts)))
        out["samples"] = n
        out["tau_max"] = max(tau, float(np.max(taus)))
    out["seconds"] = out["ladder_s"] + out["monte_carlo_s"]
    return out


def linear_protocol_cost(groups: dict, protocol: str) -> float:
    """Modelled CPU seconds of :func:`linear_answer` under a linear or cosine release (0 for
    the exponential and the step, which take milliseconds): the search's evaluation budget
    ``LINEAR_PROTOCOL_MAX_EVALS`` plus the peak-power samples, each over the converged
    series' modes at ``PROTOCOL_EVAL_S_PER_MODE``.  Beyond the paper (docs/limits.md); the
    series is built (its mode count) but nothing is solved."""
    if protocol in ("exponential", "step"):
        return 0.0
    from lamsa.core.shell.protocols import _as_protocol, _series

    tau = float(groups["tau"])
    prot = _as_protocol(protocol, tau)
    if prot.kind == "step":  # tau = 0: jump_protocol hands it to jump(), milliseconds
        return 0.0
    series = _series(float(groups["beta"]), tau, float(groups["damping"]), prot, SIGN,
                     "converged", 1e-8)
    evals = LINEAR_PROTOCOL_MAX_EVALS + 2 * 512 + PEAK_POWER_POINTS  # + first_zero's block
    return float(evals * series.n_max * PROTOCOL_EVAL_S_PER_MODE)


def linear_monte_carlo_cost(g: dict, protocol: str) -> float:
    """Modelled CPU seconds of the linear Monte Carlo of sampled groups ``g`` (arrays of
    beta, tau, H): one column per distinct (tau, H), every beta of it at once
    (``efficiency_cost.column_cost``, the solver of :func:`_linear_batch`); other
    protocols one ``jump_protocol`` per distinct point.  Beyond the paper (docs/limits.md)."""
    from lamsa.core.shell.efficiency_cost import column_cost

    beta, tau, H = (np.ravel(a) for a in np.broadcast_arrays(
        *(np.asarray(g[k], float) for k in ("beta", "tau", "H"))))
    if protocol == "step":
        tau = np.zeros_like(tau)
    if protocol not in ("exponential", "step"):
        pts = np.unique(np.stack([beta, tau, H], axis=1), axis=0)
        return float(sum(column_cost(float(t), float(h), 1, method="jump")
                         for _, t, h in pts))
    keys, counts = np.unique(np.stack([tau, H], axis=1), axis=0, return_counts=True)
    return float(sum(column_cost(float(t), float(h), int(c))
                     for (t, h), c in zip(keys, counts)))


def check_predict_cost(cost: dict, limit: float, name: str = "max_cost") -> None:
    """Refuse a prediction whose modelled cost (:func:`predict_cost`) exceeds ``limit``
    [s], with a ValueError (:class:`lamsa.device.DeviceError`) in one line: the estimate,
    its parts, the limit ``name`` and how to lower the cost or raise the limit.  Beyond the
    paper (docs/limits.md)."""
    if cost["seconds"] <= limit:
        return
    if cost["model"] != "nonlinear" and cost.get("answer_s", 0.0) > limit:
        raise DeviceError(
            f"the linear model's answer under this release is estimated at up to "
            f"{cost['answer_s']:.3g} s of computing (its converged modal series; "
            f"LINEAR_PROTOCOL_MAX_EVALS evaluations of R), over the limit {name} {limit:g} s "
            f"(docs/limits.md); use the exponential release, or raise {name}")
    if cost["model"] != "nonlinear":
        what = (" of an instantaneous release (tau = 0: each distinct damping a filtered "
                "column solve)" if cost["tau_max"] == 0.0 else "")
        raise DeviceError(
            f"samples: the linear Monte Carlo of {cost['samples']} samples{what} is estimated "
            f"at {cost['seconds']:.3g} s of computing, over the limit {name} {limit:g} s "
            f"(docs/limits.md); use fewer samples, or raise {name}")
    segs = ", ".join(map(str, cost["segments"]))
    mc = (f"; the Monte Carlo, {cost['samples']} samples at N <= {cost['mc_segments']}: "
          f"{cost['monte_carlo_s']:.3g} s" if cost["samples"] else "")
    hints = "a shorter release (smaller tau)" + (", fewer samples" if cost["samples"] else "")
    raise DeviceError(
        f"the non-linear rod's prediction is estimated at up to {cost['seconds']:.3g} s of "
        f"computing (the resolution ladder N = {segs} at tau = {cost['tau']:.3g}: "
        f"{cost['ladder_s']:.3g} s{mc}; no lift-off before t_max, the flight to its cap), over "
        f"the limit {name} {limit:g} s (docs/limits.md); use {hints}, the linear model "
        f"(--model linear), or raise {name}")


def predict_device(device, model: str = "auto", samples: int = 0, seed: int | None = 0,
                   progress: bool = False, max_cost: float | None = None) -> Prediction:
    """:meth:`lamsa.device.Device.predict` (beyond the paper, docs/device.md).

    ``max_cost`` [s]: refuse (ValueError) before any solve a prediction whose modelled cost
    (:func:`predict_cost`, a worst case) exceeds it; None: no bound."""
    samples = _check_request(device, model, samples)
    if max_cost is not None:
        limit = check_real_scalar("max_cost", max_cost)
        if not limit > 0:
            raise DeviceError(f"max_cost must be > 0 s, got {max_cost!r}")
        check_predict_cost(predict_cost(device, model, samples, seed), limit)
    groups = device.groups()
    scales = _scales_si(device)
    K = groups["curvature_length"]
    warnings = _device_warnings(device, groups)
    chosen, reason = _model_choice(device, model, samples, groups, warnings)
    predictions = {}
    profile = getattr(device, "profile", None)
    predictions["linear"] = linear_answer(groups, scales, device.protocol, profile)
    if chosen == "nonlinear" or (model == "auto" and K < K_CLOSED and chosen == "nonlinear"):
        try:
            predictions["nonlinear"] = nonlinear_answer(groups, scales, device.protocol,
                                                        progress=progress)
            nl = predictions["nonlinear"]
            if nl["jumped"] and not nl["resolution_converged"]:
                rel = max(nl[e] / abs(nl[k]) for k, e in (
                    ("t_jump_s", "t_jump_error_s"), ("takeoff_velocity_m_s",
                     "takeoff_velocity_error_m_s"), ("efficiency_percent",
                     "efficiency_error_percent"), ("jump_height_m", "jump_height_error_m"))
                    if nl[k])
                warnings.append(f"The rod's own error estimate is still {100 * rel:.2g} % at "
                                f"its finest resolution N = {nl['n_segments']} (target "
                                f"{AUTO_TOLERANCE_PERCENT:g} %): read the answer with its "
                                f"error bars (predictions.nonlinear.*_error_*).")
        except (ValueError, RuntimeError) as exc:
            warnings.append(f"The non-linear rod could not be run ({exc}); the answers are the "
                            f"linear theory's.")
            chosen, reason = "linear", reason + "; fell back to linear: " + str(exc)
    top = predictions[chosen]
    lin = predictions["linear"]
    _outcome_warnings(top, groups, warnings)
    unc = sample_data = None
    if samples > 0 or device.has_uncertainty:
        n_seg = 64
        if chosen == "nonlinear":
            n_seg = min(predictions["nonlinear"]["n_segments"], ROD_MC_SEGMENTS)
            n = samples if samples > 0 else DEFAULT_ROD_SAMPLES
            if n_seg < predictions["nonlinear"]["n_segments"]:
                warnings.append(f"The rod Monte Carlo runs at N = {n_seg} segments (the answer "
                                f"itself at N = {predictions['nonlinear']['n_segments']}): the "
                                f"spread is resolved, the discretisation error is the answer's.")
        else:
            n = samples if samples > 0 else DEFAULT_SAMPLES
        unc, per, jumped_s = monte_carlo(device, chosen, n, seed, progress=progress,
                                         warnings=warnings, n_segments=n_seg,
                                         return_samples=True)
        sample_data = {"outputs": per, "jumped": jumped_s}
        if chosen == "nonlinear":
            unc["rod_segments"] = n_seg
    if "nonlinear" in predictions and lin["jumped"] and predictions["nonlinear"]["jumped"]:
        nl = predictions["nonlinear"]
        predictions["difference_percent"] = {
            k: 100.0 * (lin[k] - nl[k]) / nl[k]
            for k in ("t_jump_s", "takeoff_velocity_m_s", "efficiency_percent", "jump_height_m")
            if nl[k]}
    return Prediction(
        groups=groups, model=chosen, model_reason=reason, jumped=top["jumped"],
        t_jump_s=top["t_jump_s"], takeoff_velocity_m_s=top["takeoff_velocity_m_s"],
        jump_height_m=top["jump_height_m"], efficiency_percent=top["efficiency_percent"],
        stored_energy_J=top["stored_energy_J"], latch_force_N=top["latch_force_N"],
        peak_power_W=top["peak_power_W"], warnings=warnings, predictions=predictions,
        uncertainty=unc, device=device.to_fields(), samples=sample_data,
        scales={"time_s": scales["time"], "height_m": scales["height"],
                "velocity_m_s": scales["velocity"], "force_N": scales["force"],
                "energy_J": scales["energy"], "power_W": scales["power"],
                "mass_kg": scales["mass"], "bending_stiffness_N_m2": scales["EI"],
                "mass_per_length_kg_m": scales["mu"]},
    )


#: samples drawn when the inputs carry ± but no --samples is given (linear model)
DEFAULT_SAMPLES = 1000
#: the same for the rod (~0.1-0.3 s per sample at N = 64): 200 samples give the mean to
#: ~7 % of the spread and the 5/95 % quantiles to ~15 % of it
DEFAULT_ROD_SAMPLES = 200
#: resolution of the rod Monte Carlo samples, at most (each sample costs ~N^3)
ROD_MC_SEGMENTS = 64


def _check_samples(samples) -> int:
    if isinstance(samples, bool):
        raise DeviceError(f"samples must be an integer in [0, {MAX_SAMPLES}], got {samples!r}")
    try:
        n = int(samples)
    except (TypeError, ValueError):
        raise DeviceError(f"samples must be an integer in [0, {MAX_SAMPLES}], "
                          f"got {samples!r}") from None
    if n != samples or not 0 <= n <= MAX_SAMPLES:
        raise DeviceError(f"samples must be an integer in [0, {MAX_SAMPLES}], got {samples!r}")
    return n


def _device_warnings(device, groups) -> list:
    w = []
    if not any(k in device.values for k in ("damping", "drag_coefficient", "decay_rate")):
        w.append("No damping given: H = 0 assumed (real strips have H ~ 0.1-2; give damping, "
                 "drag_coefficient or decay_rate).")
    m = device.material
    if m is not None and ("modulus" not in device.values or "density" not in device.values):
        lo, hi = m.modulus_range
        used = [f"E = {m.modulus:.3g} Pa (quoted range {lo:.3g}-{hi:.3g} Pa)"
                if "modulus" not in device.values else "",
                f"rho = {m.density:.4g} kg/m^3" if "density" not in device.values else ""]
        w.append(f"From the materials table ({m.name}): {', '.join(u for u in used if u)}; "
                 f"measure your strip for a trustworthy answer.")
    return w


def _outcome_warnings(top: dict, groups: dict, w: list) -> None:
    from lamsa.core.shell.asymptotics import beta_crit, tau_boundary

    if top["jumped"]:
        return
    beta, tau = groups["beta"], groups["tau"]
    bc = beta_crit()
    if beta < bc:
        w.append(f"No jump: beta = {beta:.3g} is below the jumping threshold beta_crit = "
                 f"{bc:.3f} (SI eq:betacrit): the strip is too heavy or too soft for its "
                 f"curvature.")
    elif tau > float(tau_boundary(beta)):
        w.append(f"No jump: the release is too slow (tau = {tau:.3g} > the phase boundary "
                 f"24 beta/pi^3 = {float(tau_boundary(beta)):.3g}, SI eq:tauboundary); release "
                 f"faster than {float(tau_boundary(beta)):.3g} t0.")
    else:
        w.append("No jump: the end reaction never reaches zero for these groups.")


# ---------------------------------------------------------------------- Monte Carlo
def sample_inputs(device, n: int, seed: int | None = 0) -> tuple[dict, int]:
    """``n`` seeded draws of every field that carries ±: normal with the stated standard
    deviation, redrawn where a draw leaves the field's allowed range (so the distribution is
    the normal truncated there).  Returns (SI overrides, number of redraws)."""
    from lamsa.device import FIELDS

    rng = np.random.default_rng(seed)
    out, redraws = {}, 0
    for name in sorted(device.uncertainty):
        f = FIELDS[name]
        mean = float(device.values[name].to(f.unit).magnitude)
        std = float(device.uncertainty[name].to(f.unit).magnitude)
        x = mean + std * rng.standard_normal(n)
        for _ in range(1000):
            bad = (x <= 0) if f.minimum == "positive" else (x < 0)
            if not bad.any():
                break
            redraws += int(bad.sum())
            x[bad] = mean + std * rng.standard_normal(int(bad.sum()))
        else:
            raise DeviceError(f"{f.section}.{name}: the uncertainty {std:g} is so large that "
                              f"draws keep leaving the allowed range")
        out[name] = x
    return out, redraws


def _linear_batch(g: dict, protocol: str, progress: bool = False) -> dict:
    """Dimensionless linear answers for arrays of (beta, tau, H): one column solve per
    distinct (tau, H) (every beta of it at once), on the sweep layer's thread pool."""
    from lamsa.core.shell.statics import latch_force, stored_energy

    beta, tau, H = (np.broadcast_to(np.asarray(g[k], float), np.shape(g["beta"]))
                    for k in ("beta", "tau", "H"))
    n = beta.size
    if protocol == "step":
        tau = np.zeros(n)
    out = {"jumped": np.zeros(n, bool), "t_jump": np.full(n, np.nan),
           "efficiency_percent": np.zeros(n)}
    E0 = np.array([stored_energy(b, SIGN) for b in beta])
    F0 = np.array([latch_force(b, SIGN) for b in beta])
    keys = np.stack([tau, H], axis=1)
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    inv = inv.ravel()
    if protocol not in ("exponential", "step"):
        # a protocol the column solver does not know: jump_protocol() per distinct point
        from lamsa.core.shell.jump import jump
        from lamsa.core.shell.protocols import jump_protocol

        pts = np.unique(np.stack([beta, tau, H], axis=1), axis=0, return_inverse=True)
        for k, (b, t, h) in enumerate(pts[0]):
            r = (jump(b, t, h, SIGN) if protocol in ("exponential", "step")
                 else jump_protocol(b, t, h, protocol, SIGN))
            sel = pts[1].ravel() == k
            out["jumped"][sel] = r.jumped
            out["t_jump"][sel] = r.t_jump if r.jumped else np.nan
            out["efficiency_percent"][sel] = r.efficiency_percent if r.jumped else 0.0
    else:
        from lamsa.core.shell.sweep_kernels import solve_column
        from lamsa.sweep import _thread_pool

        def one(k):
            sel = np.flatnonzero(inv == k)
            c = solve_column(float(uniq[k, 0]), float(uniq[k, 1]), beta[sel], SIGN)
            return sel, c

        import os

        threads = max(1, min(4, os.cpu_count() or 1))
        pool = _thread_pool(threads) if threads > 1 else None
        results = pool.map(one, range(uniq.shape[0])) if pool else map(one, range(uniq.shape[0]))
        for sel, c in results:
            out["jumped"][sel] = c.jumped
            out["t_jump"][sel] = np.where(c.jumped, c.t_jump, np.nan)
            out["efficiency_percent"][sel] = np.where(c.jumped, c.efficiency_percent, 0.0)
    # V from the efficiency: 100 (V^2/2)/E0 (SI "Efficiency of jumping"), V > 0 upwards
    out["takeoff_velocity"] = np.where(out["jumped"],
                                       np.sqrt(np.maximum(2 * E0 * out["efficiency_percent"]
                                                          / 100.0, 0.0)), np.nan)
    out["stored_energy"] = E0
    out["latch_force"] = F0
    return out


def monte_carlo(device, model: str, n: int, seed: int | None = 0, *, progress: bool = False,
                warnings: list | None = None, return_samples: bool = False,
                n_segments: int = 64, peak_power: bool = True):
    """Seeded Monte Carlo of the device's SI outputs through the batch kernels.

    Returns the ``uncertainty`` object: for each of :data:`OUTPUT_KEYS` a dict with
    ``mean``, ``std``, ``p05``, ``p95`` over the samples that jumped (None where none did),
    plus ``jump_probability``, ``samples``, ``seed``, ``model`` and ``inputs`` (the
    sampled fields).  With ``return_samples`` also the per-sample arrays.  The rod runs at
    ``n_segments`` for every sample (the resolution chosen for the nominal device).
    """
    n = _check_samples(n)
    if n < 2:
        raise DeviceError("samples must be >= 2 for an uncertainty estimate")
    over, redraws = sample_inputs(device, n, seed)
    si = device.si(over) if over else device.si()
    g = groups_si(**si)
    shape = (n,)
    g = {k: np.broadcast_to(np.asarray(v, float), shape) for k, v in g.items()}
    if warnings is not None and redraws:
        warnings.append(f"{redraws} Monte Carlo draw(s) fell outside the allowed range and were "
                        f"redrawn (the input distribution is a truncated normal).")
    per = {k: np.full(n, np.nan) for k in OUTPUT_KEYS}
    distinct = np.unique(np.stack([g[k] for k in ("beta", "tau", "H", "time", "velocity",
                                                   "energy", "force", "gravity")]), axis=1)
    if model == "linear" and distinct.shape[1] == 1:
        # every sample is the same device (no ± given): the deterministic answer, exactly
        one = linear_answer({"beta": float(g["beta"][0]), "tau": float(g["tau"][0]),
                             "damping": float(g["H"][0]),
                             "curvature_length": float(g["K"][0])},
                            {k: float(g[k][0]) for k in ("time", "velocity", "energy", "force",
                                                         "power", "gravity")},
                            device.protocol)
        jumped = np.full(n, one["jumped"])
        for k in OUTPUT_KEYS:
            per[k] = np.full(n, np.nan if one[k] is None else float(one[k]))
    elif model == "linear":
        d = _linear_batch(g, device.protocol, progress)
        jumped = d["jumped"]
        per["t_jump_s"] = d["t_jump"] * g["time"]
        per["takeoff_velocity_m_s"] = d["takeoff_velocity"] * g["velocity"]
        per["jump_height_m"] = np.where(jumped, per["takeoff_velocity_m_s"] ** 2
                                        / (2 * g["gravity"]), 0.0)
        per["efficiency_percent"] = d["efficiency_percent"]
        per["stored_energy_J"] = d["stored_energy"] * g["energy"]
        per["latch_force_N"] = -d["latch_force"] * g["force"]
        if peak_power:  # (False: skip its cost, e.g. in a convergence study of the mean)
            per["peak_power_W"] = _peak_power_batch(g, d, device.protocol) * g["power"]
    else:
        d = _nonlinear_batch(g, device.protocol, progress, n_segments)
        jumped = d["jumped"]
        for k in OUTPUT_KEYS:
            per[k] = d[k]
    summary = summarise(per, jumped)
    summary.update({"jump_probability": float(np.mean(jumped)), "samples": n, "seed": seed,
                    "model": model,
                    "inputs": {k: {"mean": float(np.mean(v)), "std": float(np.std(v, ddof=1))}
                               for k, v in over.items()}})
    if return_samples:
        return summary, per, jumped
    return summary


def summarise(per: dict, jumped) -> dict:
    """mean, std (ddof 1), p05, p95 of each output over the samples that jumped
    (every sample for the stored energy and the latch force, which do not need a jump)."""
    out = {}
    jumped = np.asarray(jumped, bool)
    for k, v in per.items():
        v = np.asarray(v, float)
        sel = np.isfinite(v) if k in ("stored_energy_J", "latch_force_N") else (
            jumped & np.isfinite(v))
        x = v[sel]
        if x.size == 0:
            out[k] = {"mean": None, "std": None, "p05": None, "p95": None}
            continue
        out[k] = {"mean": float(np.mean(x)),
                  "std": float(np.std(x, ddof=1)) if x.size > 1 else 0.0,
                  "p05": float(np.quantile(x, 0.05)), "p95": float(np.quantile(x, 0.95))}
    return out


def _peak_power_batch(g: dict, d: dict, protocol: str) -> np.ndarray:
    """Peak power (dimensionless, max of V dV/dT before lift-off) for every sample at once.

    Exponential release (and the step, tau = 0), under-damped modes: V(T) of SI eq:Z's
    modal sum (the terms of :class:`lamsa.core.shell.modal.ModalSeries`, vectorised over
    the samples), V = F0 [W_c f'(T) + sum_n w_n hom_n'(T)], on a grid of [0, T_jump] plus a
    grid of the release [0, 5 tau], refined around the maximum.  Samples outside that
    (over-damped modes, other protocols) use :func:`_peak_power_linear` one by one.
    """
    from lamsa.core.shell.modal import ModalSeries, ShellParameters
    from lamsa.core.shell.statics import latch_force

    n = d["jumped"].size
    out = np.full(n, np.nan)
    jumped = np.flatnonzero(d["jumped"])
    if jumped.size == 0:
        return out
    beta, H = g["beta"][jumped], g["H"][jumped]
    tau = np.zeros(jumped.size) if protocol == "step" else g["tau"][jumped]
    tj = d["t_jump"][jumped]
    if protocol not in ("exponential", "step"):
        return out
    # short releases excite higher modes: ~ 4/sqrt(tau) modes keep V' to ~1e-4
    tmin = float(np.min(tau)) if np.all(tau > 0) else 0.0
    n_top = PEAK_POWER_MODES if tmin == 0 else int(min(max(PEAK_POWER_MODES,
                                                            8.0 / math.sqrt(tmin)), 801))
    modes = np.arange(1, n_top + 1, 2, dtype=float)
    lam = (modes * math.pi) ** 4
    fast = (H**2 / 4 < lam[0])  # every mode under-damped (lam grows with n)
    for k in np.flatnonzero(~fast):  # over-damped first mode: the series object handles it
        series = ModalSeries(ShellParameters(beta[k], tau[k], H[k], SIGN), PEAK_POWER_MODES)
        out[jumped[k]] = _peak_power_linear(series.com_velocity, float(tj[k]),
                                            PEAK_POWER_BATCH_POINTS, 101)
    idx = np.flatnonzero(fast)
    if idx.size == 0:
        return out
    b_, t_, h_, T_ = beta[idx], tau[idx], H[idx], tj[idx]
    F0 = np.array([latch_force(b, SIGN) for b in b_])
    sgn = np.where((modes.astype(np.int64) // 2) % 2 == 0, 1.0, -1.0)
    wV = 4.0 * sgn / (modes * math.pi * lam)
    w = np.sqrt(lam[None, :] - 0.25 * h_[:, None] ** 2)
    tt = t_[:, None]
    D = 1.0 - h_[:, None] * tt + lam[None, :] * tt**2  # > 0 for under-damped modes... or not:
    D = np.where(D == 0, np.finfo(float).tiny, D)
    a = np.where(tt > 0, (1.0 - h_[:, None] * tt) / D, 1.0)
    b = np.where(tt > 0, lam[None, :] * tt / D, 0.0) + 0.5 * h_[:, None] * a
    # W_c = 5/384 - sum over ALL modes of w_n a_n (as ModalSeries): the modes beyond the
    # series are summed here up to n = 4001 (terms ~ n^-9 there: remainder < 1e-25)
    nn = np.arange(modes[-1] + 2, max(4002, 4 * modes[-1]), 2, dtype=float)
    sn = np.where((nn.astype(np.int64) // 2) % 2 == 0, 1.0, -1.0)
    ln = (nn * math.pi) ** 4
    Wc = np.zeros(idx.size)
    for k in range(idx.size):
        if t_[k] > 0:
            an = (1.0 - h_[k] * t_[k]) / (1.0 - h_[k] * t_[k] + ln * t_[k] ** 2)
            Wc[k] = 5.0 / 384.0 - np.sum(wV * a[k]) - np.sum(4.0 * sn / (nn * math.pi * ln) * an)

    safe_tau = np.where(t_ > 0, t_, 1.0)[:, None]
    c_cos = b - 0.5 * h_[:, None] * a  # hom_n' = e^{-HT/2} (c_cos cos wT - c_sin sin(wT)/w)
    c_sin = (a * w * w + 0.5 * h_[:, None] * b) / w

    def velocity(sl, T):  # samples sl, times T of shape (samples, points)
        f1 = np.where(t_[sl, None] > 0, -np.exp(-T / safe_tau[sl]) / safe_tau[sl], 0.0)
        Tm = T[:, :, None]
        wT = w[sl, None, :] * Tm
        damp = np.exp(-0.5 * h_[sl, None] * T)
        hp = c_cos[sl, None, :] * np.cos(wT) - c_sin[sl, None, :] * np.sin(wT)
        return F0[sl, None] * (Wc[sl, None] * f1 + damp * (hp @ wV))

    m = PEAK_POWER_BATCH_POINTS
    u = np.linspace(0.0, 1.0, m)
    T = T_[:, None] * u[None, :]
    if np.any(5.0 * t_ < 0.25 * T_):  # a release much shorter than T_jump: resolve it too
        T2 = np.minimum(5.0 * t_, T_)[:, None] * u[None, :]
        T = np.sort(np.concatenate([T, T2], axis=1), axis=1)
    best = np.full(idx.size, -np.inf)
    lo = np.zeros(idx.size)
    hi = np.zeros(idx.size)
    for start in range(0, idx.size, 64):  # blocks of samples: bounded memory
        sl = slice(start, start + 64)
        Ts = T[sl]
        V = velocity(sl, Ts)
        dV = np.gradient(V, axis=1) / np.maximum(np.gradient(Ts, axis=1), 1e-300)
        P = V * dV
        i = np.argmax(P, axis=1)
        r = np.arange(Ts.shape[0])
        best[sl] = P[r, i]
        lo[sl] = Ts[r, np.maximum(i - 1, 0)]
        hi[sl] = Ts[r, np.minimum(i + 1, Ts.shape[1] - 1)]
    uf = np.linspace(0.0, 1.0, 101)
    for start in range(0, idx.size, 64):
        sl = slice(start, start + 64)
        Tf = lo[sl, None] + (hi[sl] - lo[sl])[:, None] * uf[None, :]
        V = velocity(sl, Tf)
        dV = np.gradient(V, axis=1) / np.maximum(np.gradient(Tf, axis=1), 1e-300)
        best[sl] = np.max(V * dV, axis=1)  # the uniform fine grid only: the merged
        # coarse grid's chord slopes are first-order accurate and biased
    out[jumped[idx]] = np.maximum(best, 0.0)
    return out


#: modes and grid of the Monte Carlo peak-power evaluation (cheaper than the deterministic
#: one: V' of the truncated series is off by ~N^-2, and the grid of 2 x 201 + 101 points
#: resolves the peak to ~1e-4; tests/test_uncertainty.py measures the difference to the
#: deterministic peak power, < 1e-3 relative)
PEAK_POWER_MODES = 41
PEAK_POWER_BATCH_POINTS = 201


def rod_sample(K: float, beta: float, tau: float, H: float, protocol: str,
               n_segments: int) -> tuple:
    """One Monte Carlo sample of the rod (module level, picklable: the sweep layer maps it).

    Returns (jumped, T_jump, V_rod, efficiency, E0 [EI/l], latch force [EI/l^2],
    height_rod [l], peak power [EI/l/t0]); nan where undefined.
    """
    from lamsa.core.rod import nonlinear_jump

    nan = math.nan
    try:
        r = nonlinear_jump(K, beta, tau, H, protocol, n_segments)
    except (ValueError, RuntimeError):
        return (False, nan, nan, 0.0, nan, nan, nan, nan)
    if not r.jumped:
        return (False, nan, nan, 0.0, r.stored_energy, r.latched.latch_force, nan, nan)
    return (True, r.t_jump, r.takeoff_velocity_rod, r.efficiency_percent, r.stored_energy,
            r.latched.latch_force, r.jump_height_rod, _peak_power_rod(r))


def _nonlinear_batch(g: dict, protocol: str, progress: bool = False,
                     n_segments: int = 64) -> dict:
    """SI rod answers per sample through :func:`lamsa.sweep.run_tasks` (in-process; the same
    call runs on dask), every sample at the resolution chosen for the nominal device."""
    from lamsa.sweep import run_tasks

    n = np.shape(g["beta"])[0]
    tasks = [(float(g["K"][i]), float(g["beta"][i]), float(g["tau"][i]), float(g["H"][i]),
              protocol, int(n_segments)) for i in range(n)]
    raw = [None] * n
    for i, res in run_tasks(rod_sample, tasks, progress=progress, label="rod Monte Carlo"):
        raw[i] = res
    a = np.array(raw, dtype=float)
    jumped = a[:, 0] > 0.5
    l, t0, EI = g["length"], g["time"], g["EI"]
    return {
        "jumped": jumped,
        "t_jump_s": a[:, 1] * t0,
        "takeoff_velocity_m_s": a[:, 2] * l / t0,
        "efficiency_percent": np.where(jumped, a[:, 3], 0.0),
        "stored_energy_J": a[:, 4] * EI / l,
        "latch_force_N": -a[:, 5] * EI / l**2,
        "jump_height_m": np.where(jumped, a[:, 6] * l, 0.0),
        "peak_power_W": a[:, 7] * EI / l / t0,
    }
