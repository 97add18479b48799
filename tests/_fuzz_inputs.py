"""Input files for tests/test_cli_fuzz.py: valid tracks CSVs, device TOMLs and sweep stores
drawn by hypothesis, and mutated variants of each (issue 17: the fuzz must reach the
computations of ``fit-damping``, ``predict``, ``design``, ``verify``, not only their
refusals).

A strategy returns the path of a file in the example's folder ``base``; the file itself
is registered here (:data:`GENERATED`, keyed by a hash of its content) and written into
the run's own folder by :func:`materialise`, right before the run.  :func:`describe`
gives the content of the files an argument vector names, for the failure message (a
failing vector is reproducible from the message alone).

No lamsa import at module level (the forked child imports none of this; the stores are
made once per test process by a real ``lamsa phase`` run, :func:`_template_stores`).
"""

from __future__ import annotations

import hashlib
import math
import random
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from hypothesis import strategies as st

#: name -> ("text", str) | ("bytes", bytes) | ("tree", template folder, mutation)
GENERATED: dict[str, tuple] = {}


def _register(kind: str, payload, suffix: str, extra: str = "") -> str:
    key = payload if isinstance(payload, bytes) else str(payload).encode("utf-8", "replace")
    digest = hashlib.sha1(key + extra.encode()).hexdigest()[:12]
    name = f"gen-{digest}{suffix}"
    GENERATED.setdefault(name, (kind, payload, extra))
    return name


def materialise(argv, work: Path) -> None:
    """Write every generated file that ``argv`` names into ``work``."""
    text = " ".join(argv)
    for name, (kind, payload, extra) in GENERATED.items():
        if name not in text:
            continue
        dest = work / name
        if kind == "text":
            dest.write_text(payload, encoding="utf-8", errors="surrogatepass")
        elif kind == "bytes":
            dest.write_bytes(payload)
        else:  # a copy of a template store, then its mutation
            src = Path(payload)
            if src.is_dir():
                shutil.copytree(src, dest)
            else:
                shutil.copyfile(src, dest)
            _mutate_store(dest, extra)


def describe(argv, limit: int = 1500) -> str:
    """The generated files that ``argv`` names, for a failure message."""
    text = " ".join(argv)
    out = []
    for name, (kind, payload, extra) in GENERATED.items():
        if name in text:
            if kind == "tree":
                out.append(f"--- {name}: a copy of {payload} with mutation {extra!r}")
            else:
                body = payload if isinstance(payload, str) else repr(payload[:limit])
                out.append(f"--- {name} ({len(payload)} characters):\n{body[:limit]}")
    return "\n".join(out)


# ------------------------------------------------------------------------------ tracks

TRACK_COLUMNS = ("t", "x_left", "z_left", "x_mid", "z_mid", "x_right", "z_right")
TRACK_MUTATIONS = ("missing-column", "nan", "inf", "huge-field", "empty", "header-only",
                   "wrong-type", "short-row", "duplicate-t", "decreasing-t",
                   "duplicate-column", "binary", "few-rows", "constant", "no-header",
                   "bom-crlf", "huge-number", "latin-1")


@st.composite
def tracks_csv(draw, base: Path, mutated: float = 0.25):
    """A tracks CSV (tracks format of lamsa.tracks): an airborne strip's damped fundamental
    oscillation, sampled by a camera, with noise; ``mutated``: the chance of one of
    :data:`TRACK_MUTATIONS` (a file that must be refused in one line)."""
    n = draw(st.integers(40, 600))
    fps = draw(st.sampled_from([500.0, 1000.0, 2000.0, 5000.0, 10000.0]))
    freq = draw(st.floats(20, 200))  # Hz, well below Nyquist (fps >= 500)
    decay = draw(st.floats(0.5, 80))  # 1/s
    amp = draw(st.floats(1e-3, 2e-2))  # z_mid amplitude [m]
    half = draw(st.floats(0.01, 0.05))  # half the base [m]
    noise = draw(st.sampled_from([0.0, 0.0, 1e-7, 1e-6, 1e-5]))
    vz = draw(st.floats(-2, 2))
    spin = draw(st.floats(-5, 5))
    seed = draw(st.integers(0, 2**16))
    extra_col = draw(st.booleans())
    order = list(TRACK_COLUMNS) + (["frame"] if extra_col else [])
    if draw(st.booleans()):
        order = draw(st.permutations(order))
    rng = random.Random(seed)
    lines = ["# SIMULATED for the fuzz test (tests/_fuzz_inputs.py)"]
    lines.append(",".join(order))
    for i in range(n):
        t = i / fps
        a = amp * math.exp(-decay * t) * math.cos(2 * math.pi * freq * t)
        ang = spin * t
        c, s = math.cos(ang), math.sin(ang)
        zc = vz * t - 4.9 * t * t
        pts = {"left": (-half, 0.0), "mid": (0.0, 0.005 + a), "right": (half, 0.0)}
        row = {"t": t, "frame": float(i)}
        for k, (x, z) in pts.items():
            row[f"x_{k}"] = c * x - s * z + rng.gauss(0, noise)
            row[f"z_{k}"] = s * x + c * z + zc + rng.gauss(0, noise)
        lines.append(",".join(repr(row[k]) for k in order))
    mutation = draw(st.sampled_from(TRACK_MUTATIONS)) if draw(st.floats(0, 1)) < mutated \
        else None
    text = "\n".join(lines) + "\n"
    if mutation is not None:
        text = _mutate_tracks(draw, lines, order, mutation)
    if isinstance(text, bytes):
        return str(base / _register("bytes", text, ".csv"))
    return str(base / _register("text", text, ".csv"))


def _mutate_tracks(draw, lines, order, mutation):
    head, rows = lines[:2], lines[2:]
    j = draw(st.integers(0, len(rows) - 1))
    col = draw(st.integers(0, len(order) - 1))

    def with_field(value):
        fields = rows[j].split(",")
        fields[col] = value
        return head + rows[:j] + [",".join(fields)] + rows[j + 1:]

    if mutation == "missing-column":
        gone = draw(st.sampled_from(TRACK_COLUMNS))
        keep = [k for k in range(len(order)) if order[k] != gone]
        out = [lines[0]] + [",".join(ln.split(",")[k] for k in keep) for ln in lines[1:]]
    elif mutation == "nan":
        out = with_field("nan")
    elif mutation == "inf":
        out = with_field(draw(st.sampled_from(["inf", "-inf"])))
    elif mutation == "huge-field":
        out = with_field("1" * draw(st.sampled_from([140_000, 200_000])))
    elif mutation == "huge-number":
        out = with_field(draw(st.sampled_from(["1e308", "-1e308", "1e300", "5e-324"])))
    elif mutation == "empty":
        return ""
    elif mutation == "header-only":
        out = head
    elif mutation == "wrong-type":
        out = with_field(draw(st.sampled_from(["abc", "", "1,2", "0x10", "true", "\"1\""])))
    elif mutation == "short-row":
        out = head + rows[:j] + [",".join(rows[j].split(",")[:-1])] + rows[j + 1:]
    elif mutation == "duplicate-t":
        out = head + rows[:j + 1] + [rows[j]] + rows[j + 1:]
    elif mutation == "decreasing-t":
        out = head + list(reversed(rows))
    elif mutation == "duplicate-column":
        out = [lines[0], lines[1] + "," + order[col]] + [r + "," + r.split(",")[col]
                                                        for r in rows]
    elif mutation == "binary":
        return bytes(draw(st.lists(st.integers(0, 255), min_size=1, max_size=200)))
    elif mutation == "few-rows":
        out = head + rows[:draw(st.integers(1, 5))]
    elif mutation == "constant":
        # every frame the same positions, the time increasing
        ti = order.index("t")
        out = head + [",".join(repr(k / 1000.0) if c == ti else f
                               for c, f in enumerate(rows[0].split(",")))
                      for k in range(len(rows))]
    elif mutation == "no-header":
        out = [lines[0]] + rows
    elif mutation == "bom-crlf":  # valid: a spreadsheet's BOM and CRLF line ends
        return ("\ufeff" + "\r\n".join(lines) + "\r\n").encode("utf-8")
    else:  # latin-1: a non-UTF-8 byte in a comment
        return ("\n".join(lines) + "\n").encode("utf-8").replace(b"SIMULATED", b"SIMUL\xe9")
    return "\n".join(out) + "\n"


# ------------------------------------------------------------------------------ devices

MATERIAL_NAMES = ("PET", "polycarbonate", "PLA", "spring steel", "stainless steel",
                  "aluminium", "Sylgard 184", "natural rubber", "insect cuticle", "resilin",
                  "Mylar")
DEVICE_MUTATIONS = ("missing-strip", "unknown-field", "bad-unit", "negative", "nan",
                    "junk-value", "huge", "two-curvatures", "rise-too-high", "empty",
                    "not-toml", "binary", "wrong-type", "zero-length", "unknown-material",
                    "bad-protocol", "tiny")


def _q(value: float, unit: str) -> str:
    return f"{value:.4g} {unit}"


@st.composite
def device_fields(draw, *, deep: bool = True, instant: bool = True):
    """Fields of a valid device ([strip], [latch], [environment]; docs/device.md): small
    arches mostly (the linear model, fast), deep ones sometimes (the rod, N <= 256);
    ``instant``: the instantaneous release (release_time 0) among the release times."""
    length_mm = draw(st.floats(10, 150))
    strip = {"length": _q(length_mm, "mm"),
             "width": _q(draw(st.floats(2, 30)), "mm"),
             "thickness": _q(draw(st.floats(0.05, 1.0)), "mm")}
    # K = l kappa0: < 0.3 linear (auto picks it), up to ~2 the rod (deep)
    k = draw(st.floats(0.02, 0.3)) if not deep or draw(st.integers(0, 3)) else \
        draw(st.floats(0.3, 2.0))
    how = draw(st.sampled_from(["radius_of_curvature", "curvature", "rise"]))
    if how == "radius_of_curvature":
        strip[how] = _q(length_mm / k, "mm")
    elif how == "curvature":
        strip[how] = _q(k / (length_mm * 1e-3), "1/m")
    else:  # circular arc of arc length l and angle K: rise = (1 - cos(K/2)) / kappa0
        strip[how] = _q((1 - math.cos(k / 2)) * length_mm / k, "mm")
    if draw(st.booleans()):
        strip["material"] = draw(st.sampled_from(MATERIAL_NAMES))
        if draw(st.integers(0, 3)) == 0:
            strip["modulus"] = draw(st.sampled_from(["3.8 ± 0.3 GPa", "2 GPa", "200 GPa"]))
    else:
        strip["modulus"] = _q(draw(st.floats(0.5, 200)), "GPa")
        strip["density"] = _q(draw(st.floats(900, 8000)), "kg/m^3")
    times = ["0.1 ms", "0.5 ms", "1 ms", "2 ms", "5 ms", "20 ms"] + (["0 ms"] if instant else [])
    latch = {"release_time": draw(st.sampled_from(times)),
             "protocol": draw(st.sampled_from(["exponential", "exponential", "linear",
                                               "cosine", "step"]))}
    env = {}
    which = draw(st.sampled_from(["damping", "damping", "decay_rate", "drag_coefficient",
                                  None]))
    if which == "damping":
        env["damping"] = draw(st.sampled_from([0.0, 0.1, 0.5, 2.0, 10.0, "0.1 ± 0.02"]))
    elif which == "decay_rate":
        env["decay_rate"] = _q(draw(st.floats(0, 20)), "1/s")
    elif which == "drag_coefficient":
        env["drag_coefficient"] = _q(draw(st.floats(0, 0.01)), "N s/m^2")
    if draw(st.integers(0, 3)) == 0:
        env["gravity"] = draw(st.sampled_from(["9.81 m/s^2", "1.62 m/s^2", "0.1 m/s^2"]))
    return {"strip": strip, "latch": latch, "environment": env}


def _toml(sections: dict) -> str:
    out = []
    for sec, fields in sections.items():
        out.append(f"[{sec}]")
        for k, v in fields.items():
            out.append(f"{k} = {v!r}" if isinstance(v, (int, float)) else f'{k} = "{v}"')
        out.append("")
    return "\n".join(out)


@st.composite
def device_toml(draw, base: Path, mutated: float = 0.25, deep: bool = True,
                instant: bool = True):
    """A device file (docs/device.md), or (``mutated``) one with one of
    :data:`DEVICE_MUTATIONS`."""
    sections = draw(device_fields(deep=deep, instant=instant))
    mutation = draw(st.sampled_from(DEVICE_MUTATIONS)) if draw(st.floats(0, 1)) < mutated \
        else None
    if mutation is None:
        return str(base / _register("text", _toml(sections), ".toml"))
    strip = sections["strip"]
    field = draw(st.sampled_from(sorted(strip)))
    if mutation == "missing-strip":
        del sections["strip"]
    elif mutation == "unknown-field":
        strip[draw(st.sampled_from(["lenght", "colour", "E", ""]))] = "1 mm"
    elif mutation == "bad-unit":
        strip[field] = draw(st.sampled_from(["5 kg", "5 furlongs", "5", "mm", "1 s"]))
    elif mutation == "negative":
        strip[field] = "-" + str(strip[field])
    elif mutation == "nan":
        strip[field] = draw(st.sampled_from(["nan mm", "inf mm", "nan", "-inf GPa"]))
    elif mutation == "junk-value":
        strip[field] = draw(st.text(max_size=20).filter(lambda s: '"' not in s
                                                        and "\\" not in s
                                                        and "\n" not in s))
    elif mutation == "huge":
        strip[field] = draw(st.sampled_from(["1e308 mm", "1e300 GPa", "1e30 m"]))
    elif mutation == "tiny":
        strip[field] = draw(st.sampled_from(["1e-300 mm", "5e-324 m", "1e-30 GPa"]))
    elif mutation == "two-curvatures":
        strip["radius_of_curvature"] = "30 cm"
        strip["curvature"] = "3 1/m"
    elif mutation == "rise-too-high":
        strip.pop("radius_of_curvature", None)
        strip.pop("curvature", None)
        strip["rise"] = "1 m"
    elif mutation == "zero-length":
        strip["length"] = "0 mm"
    elif mutation == "unknown-material":
        strip["material"] = "unobtainium"
    elif mutation == "bad-protocol":
        sections["latch"]["protocol"] = draw(st.sampled_from(["", "sudden", "Exponential "]))
    elif mutation == "wrong-type":
        text = _toml(sections).replace(f'{field} = "{strip[field]}"', f"{field} = [1, 2]")
        return str(base / _register("text", text, ".toml"))
    elif mutation == "empty":
        return str(base / _register("text", "", ".toml"))
    elif mutation == "not-toml":
        return str(base / _register("text", "[strip\nlength = 5 cm\n", ".toml"))
    else:  # binary
        data = bytes(draw(st.lists(st.integers(0, 255), min_size=1, max_size=200)))
        return str(base / _register("bytes", data, ".toml"))
    return str(base / _register("text", _toml(sections), ".toml"))


#: device flags of `lamsa predict` (FLAG_FIELDS of lamsa.cli._predict): valid values
DEVICE_FLAG_VALUES = {
    "length": st.sampled_from(["5 cm", "67 mm", "0.1 m", "2 ± 0.1 cm"]),
    "width": st.sampled_from(["1 cm", "5 mm"]),
    "thickness": st.sampled_from(["0.25 mm", "0.1 mm", "0.3 ± 0.01 mm"]),
    "radius_of_curvature": st.sampled_from(["30 cm", "1 m", "10 cm"]),
    "curvature": st.sampled_from(["3 1/m", "10 1/m"]),
    "rise": st.sampled_from(["2 mm", "5 mm"]),
    "material": st.sampled_from(MATERIAL_NAMES),
    "modulus": st.sampled_from(["3.8 GPa", "2.3 ± 0.1 GPa", "200 GPa"]),
    "density": st.sampled_from(["1400 kg/m^3", "7850 kg/m^3"]),
    "release_time": st.sampled_from(["1 ms", "0 s", "0.2 ms", "5 ms"]),
    "protocol": st.sampled_from(["exponential", "linear", "cosine", "step"]),
    "gravity": st.sampled_from(["9.81 m/s^2", "1.62 m/s^2"]),
    "damping": st.sampled_from(["0", "0.1", "2", "0.1 ± 0.02"]),
    "drag_coefficient": st.sampled_from(["0 N s/m^2", "1e-4 N s/m^2"]),
    "decay_rate": st.sampled_from(["2 1/s", "0 1/s"]),
}


# ------------------------------------------------------------------------------- stores

STORE_MUTATIONS = ("none", "none", "none", "delete-chunk", "flip-chunk", "truncate",
                   "delete-metadata", "junk-metadata", "empty", "delete-attrs-key",
                   "flip-bytes")
_TEMPLATES: dict[str, Path] = {}


def _template_stores() -> dict[str, Path]:
    """Two small sweeps written by ``lamsa phase`` (.zarr and .nc), once per process."""
    if not _TEMPLATES:
        folder = Path(tempfile.mkdtemp(prefix="lamsa-fuzz-stores-"))
        src = str(Path(__file__).resolve().parents[1] / "src")
        import os

        env = dict(os.environ, PYTHONPATH=src)
        for suffix in (".zarr", ".nc"):
            out = folder / f"sweep{suffix}"
            subprocess.run([sys.executable, "-m", "lamsa.cli", "phase", "--beta", "1,10",
                            "--tau", "0.01:1:4:log", "--damping", "0.1", "--tau-block", "2",
                            "-o", str(out), "--quiet"], check=True, env=env,
                           capture_output=True, timeout=300)
            _TEMPLATES[suffix] = out
    return _TEMPLATES


def _mutate_store(dest: Path, mutation: str) -> None:
    """Damage a copied store the way a crash, a disk error or a user might."""
    files = sorted(p for p in dest.rglob("*") if p.is_file()) if dest.is_dir() else [dest]
    chunks = [p for p in files if not p.name.startswith((".z", "zarr.json"))
              and p.name != "zarr.json"]
    meta = [p for p in files if p.name in ("zarr.json", ".zattrs", ".zarray", ".zgroup",
                                           ".zmetadata")]

    def pick(xs):
        return xs[len(xs) // 2] if xs else None

    if mutation == "none":
        return
    if dest.is_file():  # a netCDF file: no chunk files or metadata files of its own
        mutation = {"delete-chunk": "truncate", "flip-chunk": "flip-bytes",
                    "delete-metadata": "truncate", "junk-metadata": "flip-bytes",
                    "delete-attrs-key": "flip-bytes"}.get(mutation, mutation)
        chunks, meta = [], []
    if mutation == "delete-chunk" and pick(chunks):
        pick(chunks).unlink()
    elif mutation == "flip-chunk" and pick(chunks):
        p = pick(chunks)
        data = bytearray(p.read_bytes())
        if data:
            data[len(data) // 2] ^= 0xFF
            p.write_bytes(bytes(data))
    elif mutation == "truncate":
        p = pick(chunks) or dest
        if p.is_file() and p.stat().st_size:
            p.write_bytes(p.read_bytes()[: max(1, p.stat().st_size // 3)])
    elif mutation == "delete-metadata" and meta:
        meta[0].unlink()
    elif mutation == "junk-metadata" and meta:
        meta[-1].write_text("{not json")
    elif mutation == "empty":
        if dest.is_dir():
            shutil.rmtree(dest)
            dest.mkdir()
        else:
            dest.write_bytes(b"")
    elif mutation == "delete-attrs-key" and meta:
        p = meta[0]
        p.write_text(p.read_text().replace("checksum", "checksun"))
    elif mutation == "flip-bytes":
        p = files[len(files) // 2] if files else None
        if p is not None:
            data = bytearray(p.read_bytes())
            for k in range(0, len(data), max(1, len(data) // 7)):
                data[k] ^= 0x55
            p.write_bytes(bytes(data))


@st.composite
def sweep_store(draw, base: Path):
    """A store written by ``lamsa phase`` (.zarr or .nc), intact or damaged."""
    suffix = draw(st.sampled_from([".zarr", ".nc"]))
    mutation = draw(st.sampled_from(STORE_MUTATIONS))
    template = _template_stores()[suffix]
    return str(base / _register("tree", str(template), suffix, extra=mutation))
