"""run_batch: one bad photo never stops a run; the summary; --resume; retries; Dask gives the same files.

The Dask tests start a local cluster (a few seconds each); the kill test kills a worker process
in the middle of a run and checks that every input ends done or failed with a reason, and that no
output is left half written.
"""
from __future__ import annotations

import csv
import json
import os
import signal
import threading
import time

import cloudpickle
import pytest

from creator_nb.batch import find_inputs, options_from, run_batch
from creator_nb.batch.job import SIDECAR, finished, run_job
from creator_nb.batch.runner import SUMMARY_COLUMNS, local_cluster

from .conftest import blank_page

#: Record fields that depend on the machine's speed or the process, not on the inputs.
TIMING = ("seconds", "stages", "peak_mb", "attempts")


def same_outcome(rec):
    return {k: v for k, v in rec.items() if k not in TIMING}


def glb_bytes(out):
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*.glb"))}


@pytest.fixture
def mixed(drawings):
    """Good drawings, a blank page and a file that is no picture, in one folder."""
    (drawings / "blank.jpg").write_bytes(blank_page())
    (drawings / "broken.png").write_bytes(b"not a picture at all")
    return drawings


def read_summary(out):
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return rows, json.loads((out / "summary.json").read_text())


def test_bad_photos_are_reported_and_the_rest_is_made(mixed, tmp_path):
    out = tmp_path / "out"
    seen = []
    s = run_batch(find_inputs(mixed, out), options_from("glb"), out, progress=lambda r, c: seen.append(c))
    rows, doc = read_summary(out)
    by = {r["name"]: r for r in rows}
    assert list(rows[0]) == list(SUMMARY_COLUMNS) and len(rows) == 4
    assert by["blank"]["status"] == "failed" and by["blank"]["error"] == "SegmentationError"
    assert by["broken"]["status"] == "failed" and by["broken"]["error"] == "ImageError"
    assert all(by[n]["message"] and by[n]["hint"] for n in ("blank", "broken"))
    good = [r for r in rows if r["status"] == "done"]
    assert len(good) == 2 and all(int(r["glb_bytes"]) == (out / f"{r['name']}.glb").stat().st_size for r in good)
    assert doc["counts"] == {"done": 2, "skipped": 0, "failed": 2} and s.count("failed") == 2
    assert [c["left"] for c in seen] == [3, 2, 1, 0]
    assert sorted(p.name for p in out.iterdir() if p.suffix == ".glb") == sorted(f"{r['name']}.glb" for r in good)


def test_resume_skips_what_is_there_and_makes_what_changed(drawings, tmp_path):
    out = tmp_path / "out"
    opts = options_from("glb", motion="wave")
    first = run_batch(find_inputs(drawings, out), opts, out, progress=False)
    assert first.count("done") == 2
    mtimes = {p: p.stat().st_mtime_ns for p in out.glob("*.glb")}
    again = run_batch(find_inputs(drawings, out), opts, out, resume=True, progress=False)
    assert again.count("skipped") == 2
    assert {p: p.stat().st_mtime_ns for p in out.glob("*.glb")} == mtimes
    assert [r["sizes"] for r in again.records] == [r["sizes"] for r in first.records]
    changed = sorted(drawings.iterdir())[0]
    changed.write_bytes(changed.read_bytes() + b"\0")        # new bytes: made again
    third = run_batch(find_inputs(drawings, out), opts, out, resume=True, progress=False)
    assert [r["status"] for r in third.records] == ["done", "skipped"]
    other = run_batch(find_inputs(drawings, out), options_from("glb", motion="jump"), out, resume=True,
                      progress=False)
    assert other.count("done") == 2                       # other options: made again


def flaky_task(job, options):
    """Fails once per input (a marker file remembers), then works."""
    marker = f"{job.sidecar}.tried"
    if not os.path.exists(marker):
        open(marker, "w").close()
        raise RuntimeError("a passing problem")
    return run_job(job, options)


def broken_task(job, options):
    raise ZeroDivisionError("always")


def test_an_unexpected_error_is_retried_once_then_reported(drawings, tmp_path):
    out = tmp_path / "out"
    jobs = find_inputs(drawings, out)
    s = run_batch(jobs, options_from("glb"), out, progress=False, task=flaky_task)
    assert [(r["status"], r["attempts"]) for r in s.records] == [("done", 2), ("done", 2)]
    s = run_batch(jobs, options_from("glb"), out, progress=False, task=broken_task)
    assert all(r["status"] == "failed" and r["error"] == "ZeroDivisionError" and r["attempts"] == 2
               and "unexpected error: always" in r["message"] and "bug" in r["hint"] for r in s.records)


@pytest.fixture(scope="module")
def cluster():
    client = local_cluster(2, memory_limit="2GB")
    yield client
    c = client.cluster
    client.close()
    c.close()


def test_two_workers_make_the_same_files_and_summary_as_a_serial_run(mixed, tmp_path, cluster):
    opts = options_from("glb,obj", motion="jump")
    serial = run_batch(find_inputs(mixed, tmp_path / "serial"), opts, tmp_path / "serial", progress=False)
    par = run_batch(find_inputs(mixed, tmp_path / "dask"), opts, tmp_path / "dask", client=cluster, progress=False)
    assert par.workers == 2 and len(par.worker_peak_mb) == 2 and par.dashboard.startswith("http")
    assert glb_bytes(tmp_path / "serial") == glb_bytes(tmp_path / "dask")
    assert len(glb_bytes(tmp_path / "dask")) == 2

    def outcome(s, root):
        return [{**same_outcome(r), "input": r["input"], "outputs": {k: os.path.relpath(v, root)
                for k, v in r["outputs"].items()}} for r in s.records]
    assert outcome(serial, tmp_path / "serial") == outcome(par, tmp_path / "dask")
    srows, _ = read_summary(tmp_path / "serial")
    drows, _ = read_summary(tmp_path / "dask")
    cols = [c for c in SUMMARY_COLUMNS if not c.endswith("_s") and c not in ("seconds",)]
    assert [[r[c] for c in cols] for r in srows] == [[r[c] for c in cols] for r in drows]


def dying_task(job, options):
    """Kills the worker that runs it, every time."""
    os.kill(os.getpid(), signal.SIGKILL)


def test_a_task_that_kills_its_worker_twice_is_reported(drawings, tmp_path, cluster):
    import creator_nb.batch.runner  # noqa: F401
    import sys
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        out = tmp_path / "out"
        jobs = find_inputs(drawings, out)[:1]
        s = run_batch(jobs, options_from("glb"), out, client=cluster, progress=False, task=dying_task)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    (rec,) = s.records
    assert rec["status"] == "failed" and rec["error"] == "KilledWorker"
    assert "died each time" in rec["message"] and "memory" in rec["hint"]
    rows, _ = read_summary(out)
    assert rows[0]["error"] == "KilledWorker"


@pytest.fixture
def own_cluster():
    """A cluster of its own (the kill test must not inherit workers other tests killed)."""
    client = local_cluster(2, memory_limit="2GB")
    yield client
    c = client.cluster
    client.close()
    c.close()


def test_a_worker_killed_mid_run_loses_nothing(drawings, drawing_bytes, tmp_path, own_cluster):
    cluster = own_cluster
    for i in range(3):                                  # six inputs, so the run outlasts the kill
        for name, data in drawing_bytes.items():
            (drawings / f"{name}-copy{i}.jpg").write_bytes(data)
    out = tmp_path / "out"
    jobs = find_inputs(drawings, out)
    killed = []

    def kill_one_busy_worker():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not killed:
            busy = [w for w, keys in cluster.processing().items() if keys]
            if busy:
                pid = cluster.run(os.getpid, workers=busy[:1])[busy[0]]
                time.sleep(0.5)                         # well inside the task
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.05)

    t = threading.Thread(target=kill_one_busy_worker)
    t.start()
    opts = options_from("glb,gif", motion="jump", size=64)
    s = run_batch(jobs, opts, out, client=cluster, progress=False)
    t.join()
    assert killed, "no worker was busy to kill"
    assert len(s.records) == len(jobs)
    for job, rec in zip(jobs, s.records):
        assert rec["status"] in ("done", "failed"), rec
        if rec["status"] == "failed":
            assert rec["message"] and rec["hint"]
        else:
            assert finished(job, opts) is not None     # every file there with the size and hash recorded
    assert not [p for p in out.rglob("*") if p.name.startswith(".tmp-")]
    for p in out.glob("*.glb"):                           # no output without its sidecar
        assert (out / f"{p.stem}{SIDECAR}").exists()
    assert s.count("done") == len(jobs)                   # the killed task ran again elsewhere


def test_a_running_cluster_is_reached_by_its_address(drawings, tmp_path, cluster):
    out = tmp_path / "out"
    jobs = find_inputs(drawings, out)[:1]
    s = run_batch(jobs, options_from("obj"), out, scheduler=cluster.scheduler.address, progress=False)
    assert s.count("done") == 1 and s.workers >= 1 and (out / f"{jobs[0].name}.obj").stat().st_size > 0
    assert cluster.status == "running"                   # the run closed its own client, not the cluster
