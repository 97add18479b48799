"""Helpers shared by the CLI sub-commands: errors, JSON output, axis parsing."""

from __future__ import annotations

import json
import math
import sys

import numpy as np

__all__ = ["UserError", "print_json", "parse_axis", "parse_modes", "to_jsonable"]


class UserError(ValueError):
    """A mistake in the user's input: printed as one line, exit status 2."""


def to_jsonable(obj):
    """Convert numpy scalars/arrays and non-finite floats to JSON-friendly values (NaN -> null)."""
    if isinstance(obj, dict):
        return {k: to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [to_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        value = float(obj)
        return value if math.isfinite(value) else None
    return obj


def print_json(obj, stream=None) -> None:
    """Print ``obj`` as one JSON document (NaN/inf become null)."""
    stream = stream or sys.stdout
    json.dump(to_jsonable(obj), stream, indent=2, allow_nan=False)
    stream.write("\n")


def parse_axis(name: str, text: str, *, positive: bool = False) -> np.ndarray:
    """Parse an axis: ``A:B:N`` (linear), ``A:B:N:log`` (log-spaced, as numpy.logspace,
    endpoints included) or a comma-separated list ``v1,v2,...``.

    Raises :class:`UserError` naming ``name`` for an empty or inverted range, N < 1,
    non-positive values on a log axis, or non-finite numbers.
    """
    text = str(text).strip()
    if not text:
        raise UserError(f"--{name}: empty value")
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] != "log"):
                raise UserError(f"--{name}: expected A:B:N or A:B:N:log, got {text!r}")
            a, b = float(parts[0]), float(parts[1])
            try:
                n = int(parts[2])
            except ValueError:
                raise UserError(f"--{name}: N must be an integer >= 1, got {parts[2]!r}") from None
            if n < 1:
                raise UserError(f"--{name}: N must be an integer >= 1, got {n}")
            if not (math.isfinite(a) and math.isfinite(b)):
                raise UserError(f"--{name}: range ends must be finite, got {text!r}")
            if b < a or (b == a and n > 1):
                raise UserError(f"--{name}: empty or inverted range {a} to {b}")
            if len(parts) == 4:
                if a <= 0 or b <= 0:
                    raise UserError(f"--{name}: a log axis needs values > 0, got {text!r}")
                values = np.logspace(math.log10(a), math.log10(b), n)
                values[0], values[-1] = a, b
            else:
                values = np.linspace(a, b, n)
        else:
            values = np.array([float(v) for v in text.split(",") if v.strip() != ""])
            if values.size == 0:
                raise UserError(f"--{name}: empty list")
    except UserError:  # a ValueError too: keep its specific message
        raise
    except ValueError:
        raise UserError(f"--{name}: not a number in {text!r}") from None
    if not np.all(np.isfinite(values)):
        raise UserError(f"--{name}: values must be finite, got {text!r}")
    if positive and np.any(values <= 0):
        raise UserError(f"--{name}: values must be > 0, got {text!r}")
    return values


def parse_modes(text: str):
    """``converged`` | ``paper`` | a positive integer N (an argparse ``type``)."""
    import argparse

    text = str(text).strip()
    if text in ("converged", "paper"):
        return text
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be 'converged', 'paper' or a positive integer, got {text!r}"
        ) from None
    if n < 1:
        raise argparse.ArgumentTypeError(
            f"must be 'converged', 'paper' or a positive integer, got {text!r}"
        )
    return n
