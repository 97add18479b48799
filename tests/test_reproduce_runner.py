"""The runner of ``lamsa reproduce`` (issue 20): timings.json, the run-scoped cache."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lamsa.cli import main
from lamsa.figures import run_cache, shared


def test_timings_json_has_every_figure(tmp_path, capsys):
    names = ["release_beta10_tau0.01_H0.1", "si_release_protocols"]
    assert main(["reproduce", "--quick", "--quiet", "-o", str(tmp_path),
                 "--only", ",".join(names)]) == 0
    rec = json.loads((tmp_path / "timings.json").read_text())
    assert list(rec["figures"]) == names
    for name in names:
        t = rec["figures"][name]
        assert t["wall_s"] >= 0 and t["cpu_s"] >= 0 and t["paper_ref"]
    assert rec["quick"] is True and rec["total_wall_s"] >= sum(
        rec["figures"][n]["wall_s"] for n in names) - 1e-3  # rounding to 1 ms each
    out = capsys.readouterr()
    assert str(tmp_path / "timings.json") in out.out
    assert out.err == ""  # --quiet: no progress, no per-figure lines


def test_shared_computes_each_call_once_inside_a_run():
    calls = []

    def work(x, *, k=1):
        calls.append((float(np.sum(x)), k))
        return float(np.sum(x)) * k

    a = np.linspace(0, 1, 5)
    with run_cache():
        assert shared(work, a, k=2) == shared(work, a.copy(), k=2) == 5.0
        assert shared(work, a, k=3) == 7.5  # other arguments: computed
        assert shared(work, a[::-1].copy(), k=2) == 5.0  # other array bytes: computed
    assert len(calls) == 3
    shared(work, a, k=2)  # outside a run: no cache
    assert len(calls) == 4
    with pytest.raises(TypeError, match="cannot key"):
        with run_cache():
            shared(work, object())
