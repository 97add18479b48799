"""Sweeps on dask.distributed: a real scheduler and workers on 127.0.0.1, faults, open sockets.

The cluster is a real `dask scheduler` and two `dask worker --no-nanny` processes bound to
127.0.0.1 (killed in the end, by process id).  LAMSA_FAULT_DELAY slows each chunk on the
workers so that a kill lands mid-sweep.  Every failure must end `lamsa phase` with one
line on stderr and exit status 2 within --dask-timeout (plus start-up slack), keeping
the finished blocks.
"""

import ipaddress
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
import xarray as xr

from lamsa.cli import main
from lamsa.store import verify
from lamsa.sweep import open_sweep, sweep

distributed = pytest.importorskip("distributed")

BETA = [0.3, 1.0, 3.0]
TAU = [0.1, 0.25, 0.4, 0.7, 1.1, 1.6]
DAMPING = [0.0, 0.1]
TAU_BLOCK = 1  # 12 blocks
CLI = ["phase", "--beta", ",".join(map(repr, BETA)), "--tau", ",".join(map(repr, TAU)),
       "--damping", ",".join(map(repr, DAMPING)), "--tau-block", str(TAU_BLOCK), "--quiet"]
_MAIN = "import sys; from lamsa.cli import main; sys.exit(main())"
#: slack over --dask-timeout for the exit: the health poll (<= 1 s), closing the client (<= 5 s
#: bounded in lamsa.sweep) and interpreter start/stop on a loaded 2-core machine
EXIT_SLACK = 20.0


def _dask_exe():
    exe = Path(sys.executable).with_name("dask")
    return str(exe) if exe.exists() else shutil.which("dask")


def _env(**extra):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    for k in ("LAMSA_FAULT_KILL", "LAMSA_FAULT_DELAY"):
        env.pop(k, None)
    env.update({k: str(v) for k, v in extra.items()})
    return env


def _stop(proc):
    if proc.poll() is None:
        proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)


@contextmanager
def real_cluster(tmp_path, delay=0.0):
    """A `dask scheduler` and two `dask worker` processes, all on 127.0.0.1."""
    exe = _dask_exe()
    if exe is None:
        pytest.skip("no `dask` command")
    sf = tmp_path / "scheduler.json"
    env = _env(LAMSA_FAULT_DELAY=delay)
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    procs = []
    try:
        sched = subprocess.Popen([exe, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                  "--dashboard-address", "127.0.0.1:0", "--no-show",
                                  "--scheduler-file", str(sf)], **quiet)
        procs.append(sched)
        t0 = time.monotonic()
        address = None
        while address is None:
            assert sched.poll() is None, "dask scheduler exited"
            assert time.monotonic() - t0 < 90, "dask scheduler did not start"
            try:
                address = json.loads(sf.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        workers = [subprocess.Popen([exe, "worker", address, "--host", "127.0.0.1",
                                     "--nthreads", "1", "--no-nanny", "--no-dashboard"],
                                    **quiet) for _ in range(2)]
        procs += workers
        with distributed.Client(address, timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
        yield address, sched, workers
    finally:
        for p in procs:
            _stop(p)


@pytest.fixture(scope="module")
def reference():
    # the column path: a dask run never takes the small-grid (point by point) path, which this
    # 36-point grid would take in-process (docs/phase.md "Small grids")
    return sweep(BETA, TAU, DAMPING, tau_block=TAU_BLOCK, progress=False, small_grid=False)


def _n_complete(store):
    d = Path(store) / "chunk_done" / "c"
    return sum(1 for _ in d.rglob("*") if _.is_file()) if d.exists() else 0


def _phase_child(address, out, timeout):
    return subprocess.Popen([sys.executable, "-c", _MAIN, *CLI, "-o", str(out), "--scheduler",
                             address, "--dask-timeout", str(timeout)], env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_blocks(proc, out, n, limit=120):
    t0 = time.monotonic()
    while _n_complete(out) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < limit
        time.sleep(0.02)


@pytest.mark.slow  # ~15 s unloaded (three dask processes start), ~60 s on a loaded machine
def test_real_cluster_equals_in_process_and_survives_losing_a_worker(tmp_path, reference):
    out = tmp_path / "d.zarr"
    with real_cluster(tmp_path, delay=0.25) as (address, _, workers):
        proc = _phase_child(address, out, 60)
        _wait_blocks(proc, out, 2)
        workers[0].send_signal(signal.SIGKILL)  # mid-sweep: its chunk is rescheduled
        _, err = proc.communicate(timeout=240)
        assert proc.returncode == 0, err
    xr.testing.assert_identical(open_sweep(out), reference)
    assert verify(out).intact


@pytest.mark.slow
@pytest.mark.parametrize("victim", ["workers", "scheduler"])
def test_real_cluster_lost_ends_in_one_line_within_the_timeout(tmp_path, reference, victim):
    out = tmp_path / "d.zarr"
    timeout = 10.0
    with real_cluster(tmp_path, delay=0.5) as (address, sched, workers):
        proc = _phase_child(address, out, timeout)
        _wait_blocks(proc, out, 1)
        for p in (workers if victim == "workers" else [sched]):
            p.send_signal(signal.SIGKILL)
        t0 = time.monotonic()
        _, err = proc.communicate(timeout=timeout + 60)
        elapsed = time.monotonic() - t0
    assert proc.returncode == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert ("no worker" if victim == "workers" else "scheduler") in lines[0]
    assert "finished and kept" in lines[0]
    assert elapsed < timeout + EXIT_SLACK, elapsed
    rep = verify(out)  # the finished blocks are on disk, intact; the rest is missing
    assert rep.count("complete") >= 1 and rep.count("damaged") == 0
    assert rep.count("missing") >= 1
    sweep(BETA, TAU, DAMPING, tau_block=TAU_BLOCK, output=out, resume=True, progress=False,
          small_grid=False)  # the column path, as the dask run and the reference
    xr.testing.assert_identical(open_sweep(out), reference)


def test_port_that_is_not_a_scheduler_and_tls_end_in_one_line(tmp_path, capsys):
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    conns = []
    threading.Thread(target=lambda: [conns.append(srv.accept()) for _ in range(8)],
                     daemon=True).start()
    port = srv.getsockname()[1]
    try:
        for addr, msg in ((f"tcp://127.0.0.1:{port}", "no dask scheduler answered"),
                          (f"tls://127.0.0.1:{port}", "tls")):
            t0 = time.monotonic()
            rc = main(CLI + ["-o", str(tmp_path / "x.nc"), "--scheduler", addr,
                             "--dask-timeout", "2"])
            elapsed = time.monotonic() - t0
            err = capsys.readouterr().err.strip()
            assert rc == 2 and msg in err and "\n" not in err, err
            # 2 s timeout + the 2 s guard in lamsa.sweep._connect + a loaded machine
            assert elapsed < 2 + 2 + 10
    finally:
        srv.close()
        for c, _ in conns:
            c.close()
    assert not (tmp_path / "x.nc").exists()


def _listening():
    """(ip, port) of every listening TCP socket of this process (psutil or /proc/net/tcp*)."""
    try:
        import psutil
    except ImportError:
        psutil = None
    if psutil is not None:
        return {(c.laddr.ip, c.laddr.port) for c in psutil.Process().net_connections("inet")
                if c.status == psutil.CONN_LISTEN}
    inodes = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    out = set()
    for name in ("tcp", "tcp6"):
        try:
            lines = Path(f"/proc/net/{name}").read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if f[3] != "0A" or f[9] not in inodes:  # 0A: LISTEN
                continue
            hexip, hexport = f[1].split(":")
            raw = bytes.fromhex(hexip)
            # /proc stores the address as 32-bit words in host (little-endian) order
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            out.add((str(ipaddress.ip_address(raw)), int(hexport, 16)))
    return out


@pytest.mark.parametrize("dashboard", [None, "127.0.0.1:0"])
def test_local_scheduler_listens_on_loopback_only(monkeypatch, dashboard):
    monkeypatch.setenv("LAMSA_FAULT_DELAY", "0.1")  # the workers are threads of this process
    before = _listening()
    seen, done = set(), threading.Event()

    def run():
        try:
            sweep(BETA, TAU[:4], [0.1], tau_block=1, scheduler="local", dashboard=dashboard,
                  progress=False)
        finally:
            done.set()

    t = threading.Thread(target=run)
    t.start()
    while not done.is_set():
        seen |= _listening() - before
        time.sleep(0.02)
    t.join()
    assert seen  # dask's HTTP servers (health, metrics) were seen...
    for ip, port in seen:  # ...and every one listens on the loopback address only
        assert ipaddress.ip_address(ip).is_loopback, (ip, port)
