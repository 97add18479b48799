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


# ------------------------------------------------- the parallel runner (issue 20, repro)
# Module-level figure and job functions: the worker processes import them by name.

def _count_job(x, log):
    """A pure job that leaves one line in ``log`` per evaluation (to count them)."""
    with open(log, "a") as fh:
        fh.write(f"{x}\n")
    return float(np.sum(np.sqrt(np.arange(x))))


def _fig_a(outdir, quick):
    from pathlib import Path

    log = str(Path(outdir).parent.parent / "jobs.log")
    v = shared(_count_job, 1000, log) + shared(_count_job, 10, log)
    path = Path(outdir) / "a.txt"
    path.write_text(repr(v))
    return [path]


def _fig_b(outdir, quick):
    from pathlib import Path

    log = str(Path(outdir).parent.parent / "jobs.log")
    path = Path(outdir) / "b.txt"
    path.write_text(repr(2 * shared(_count_job, 1000, log)))
    return [path]


def _fig_c(outdir, quick):
    from pathlib import Path

    path = Path(outdir) / "c.txt"
    path.write_text("no jobs")
    return [path]


@pytest.mark.parametrize("workers", [1, 2])
def test_runner_shares_jobs_and_gives_the_serial_results(tmp_path, workers):
    """Two workers: each distinct job runs once though two figures declare it, every
    figure is made, and the files are those of the serial run (computed in process)."""
    import functools

    from lamsa.figures import Figure, Job
    from lamsa.figures.runner import make_figures

    work = tmp_path / "work"
    log = str(tmp_path / "jobs.log")
    jobs_a = functools.partial(_declared, log=log, both=True)
    jobs_b = functools.partial(_declared, log=log, both=False)
    figs = [Figure("a", "test", _fig_a, jobs=jobs_a, cost=1.0),
            Figure("b", "test", _fig_b, jobs=jobs_b, cost=1.0),
            Figure("c", "test", _fig_c, cost=5.0)]
    seen = []
    recs = make_figures(figs, work, True, workers=workers, on_done=lambda r: seen.append(r.name),
                        on_status=lambda s: None)
    assert [r.name for r in recs] == ["a", "b", "c"] and sorted(seen) == ["a", "b", "c"]
    got = {p.name: p.read_text() for r in recs for p in r.paths}
    v1000, v10 = (float(np.sum(np.sqrt(np.arange(n)))) for n in (1000, 10))
    assert got == {"a.txt": repr(v1000 + v10), "b.txt": repr(2 * v1000), "c.txt": "no jobs"}
    # each distinct call once: the run cache (serial) or the job list (workers)
    assert sorted(open(log).read().split()) == ["10", "1000"]
    for r in recs:
        assert r.wall_s >= 0 and r.cpu_s >= 0 and r.outdir == work / r.name
    assert Job(_count_job, (10, log)).key() == Job(_count_job, (10, log), cost=9).key()


def _declared(quick, *, log, both):
    from lamsa.figures import Job

    jobs = [Job(_count_job, (1000, log), cost=2.0)]
    if both:
        jobs.append(Job(_count_job, (10, log), cost=1.0))
        jobs.append(Job(_count_job, (10, log), cost=1.0))  # declared twice: once
    return jobs


def test_runner_reraises_a_failed_figure(tmp_path):
    from lamsa.figures import Figure
    from lamsa.figures.runner import make_figures

    with pytest.raises(ZeroDivisionError):
        make_figures([Figure("bad", "test", _fig_bad), Figure("c", "test", _fig_c)],
                     tmp_path, True, workers=2)


def _fig_bad(outdir, quick):
    return [1 / 0]


def test_workers_option_is_checked_and_limits_agree(tmp_path, capsys):
    from lamsa.cli import _reproduce
    from lamsa.figures import runner

    assert _reproduce.MAX_WORKERS == runner.MAX_WORKERS
    for bad in ("0", str(runner.MAX_WORKERS + 1)):
        assert main(["reproduce", "--quick", "-o", str(tmp_path), "--workers", bad]) == 2
        err = capsys.readouterr().err
        assert "--workers must be in [1, 32]" in err and "Traceback" not in err
    with pytest.raises(ValueError, match="workers"):
        runner.make_figures([], tmp_path, True, workers=0)


def test_zone_map_in_row_blocks_is_the_whole_map(monkeypatch):
    """latch_zone's jobs (blocks of motor-force rows, lamsa.figures.latch.zone_rows) join
    into exactly the map of one zone_map call over the grid: the runs are independent."""
    import xarray as xr

    from lamsa.figures import latch as fl
    from lamsa.latch import make_body, zone_map

    n = 2
    monkeypatch.setitem(fl._ZONE_ROWS_PER_JOB, "massspring", 1)  # two blocks of one row
    maps = fl.zone_data(n=n)
    for (body, title) in fl._ZONE_TITLES:
        F = np.geomspace(*fl.ZONE_FORCES, n)
        R = np.geomspace(*fl.ZONE_RADII, n)
        whole = zone_map(make_body(body), F, R, friction=fl.ZONE_FRICTION, dt=1e-2)
        xr.testing.assert_identical(maps[title], whole)
    assert len(fl._zone_calls(n, 1e-2, True)[fl._ZONE_TITLES[1][1]]) == n  # shell: row blocks


def test_cli_with_two_workers_writes_every_figure_and_its_timings(tmp_path, capsys):
    names = ["si_release_protocols", "release_beta10_tau0.01_H0.1"]
    assert main(["reproduce", "--quick", "--quiet", "--workers", "2", "-o", str(tmp_path),
                 "--only", ",".join(names)]) == 0
    rec = json.loads((tmp_path / "timings.json").read_text())
    assert list(rec["figures"]) == names and rec["workers"] == 2  # the requested order
    for name in names:
        t = rec["figures"][name]
        assert (tmp_path / f"{name}.png").stat().st_size > 0
        assert t["cpu_s"] >= t["jobs_cpu_s"] == 0.0 and t["finished_at_s"] <= rec["total_wall_s"]
    assert not list(tmp_path.glob(".lamsa-reproduce-*"))  # the private folders are gone
    assert capsys.readouterr().err == ""
