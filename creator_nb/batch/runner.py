"""Run a batch of photos of drawings, serially or on Dask, and write the summary table.

:func:`run_batch` takes the jobs of :func:`creator_nb.batch.inputs.find_inputs` and runs
:func:`creator_nb.batch.job.run_job` for each: in this process, on a local
``dask.distributed`` cluster (``workers=N``: N processes of one thread each, each with a
memory limit), or on an existing cluster (``scheduler="tcp://host:8786"``). The outputs are the
same either way (each job is deterministic and alone writes its files).

* One bad input never stops the run: its record says ``failed`` with the error's message and
  hint. An unexpected error (a bug) is retried once, then reported.
* A worker that dies mid-task (killed, or over its memory limit) loses nothing: its task runs
  again on another worker; a task whose workers keep dying (:data:`WORKER_DEATHS`) is reported. Every
  output is written atomically and its sidecar last, so an interrupted job leaves no half file
  (temporary files left by a killed process are removed at the end of the run).
* ``resume=True`` skips inputs whose outputs are already there for the same input bytes and
  options (:func:`creator_nb.batch.job.finished`).
* The summary, ``summary.csv`` and ``summary.json`` in the output folder, gives every input's
  result, time per stage, sizes, and the error's message and hint.
"""
from __future__ import annotations

import csv
import io
import json
import logging
import os
import platform
import resource
import time
from dataclasses import dataclass, field
from pathlib import Path

from creator_nb.batch.inputs import check_writable
from creator_nb.batch.job import FORMATS, STAGES, Job, Options, finished, run_job
from creator_nb.errors import BatchError, ExportError
from creator_nb.io.atomic import write_atomic

__all__ = ["run_batch", "Summary", "local_cluster", "connect", "measured_job", "WORKER_DEATHS", "SUMMARY_COLUMNS",
           "CONNECT_TIMEOUT",
           "write_summary"]

#: Worker deaths a task survives on a local cluster (it runs again on another worker); one more
#: and it is reported. Two, not one: Dask may close the nanny of a killed worker's replacement
#: too (seen under heavy load), which counts as a second death for the tasks it held.
WORKER_DEATHS = 2
#: Seconds to wait for a scheduler to answer before giving up.
CONNECT_TIMEOUT = 5.0
#: Columns of summary.csv (summary.json holds the full records).
SUMMARY_COLUMNS = ("input", "name", "status", "seconds", *[f"{s}_s" for s in STAGES], "models", "vertices",
                   "joints", "input_bytes", *[f"{f}_bytes" for f in FORMATS], "error", "message", "hint",
                   "attempts")
#: The message of a task whose worker died each time it ran it.
_KILLED = ("the worker process running it died each time it ran it (killed, or over its memory limit{limit}).",
           "Run it alone (creator-nb convert FILE OUT) to see whether it needs more memory; "
           "raise --memory-limit, or shrink the photo.")
_BUG = "This is a bug in creator_nb, not a problem of the photo: please report it with the photo."


@dataclass
class Summary:
    """What a run did.

    Attributes
    ----------
    records : list of dict
        One per input, in input order (see :func:`creator_nb.batch.job.run_job`); skipped inputs
        have ``status="skipped"`` and the record of the run that made them.
    seconds : float
        Wall time of the run.
    workers : int
        Processes that ran jobs (1 for a serial run).
    worker_peak_mb : list of float
        Peak resident memory of each worker process (of this process for a serial run).
    cpu_seconds : float
        CPU time (user + system) the processes running jobs spent during the run: on a shared
        machine, where the wall time depends on what else runs, this is the cost of the work.
    dashboard : str
        The Dask dashboard's address ('' for a serial run).
    csv_path, json_path : pathlib.Path or None
        The summary files written.
    """

    records: list
    seconds: float = 0.0
    workers: int = 1
    worker_peak_mb: list = field(default_factory=list)
    cpu_seconds: float = 0.0
    dashboard: str = ""
    csv_path: Path | None = None
    json_path: Path | None = None

    def count(self, status) -> int:
        return sum(r["status"] == status for r in self.records)

    @property
    def failed(self) -> list:
        return [r for r in self.records if r["status"] == "failed"]

    def __repr__(self):
        return (f"Summary({len(self.records)} inputs: {self.count('done')} done, {self.count('skipped')} skipped, "
                f"{self.count('failed')} failed, {self.seconds:.1f} s on {self.workers} worker(s))")


def _cpu_s() -> float:
    """CPU seconds (user + system) this process has used."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _peak_mb() -> float:
    """This process's peak resident memory, MB.

    On Linux ``VmHWM`` of ``/proc/self/status``: ``ru_maxrss`` is kept across ``execve``, so a
    spawned worker would report its parent's peak at the fork (a benchmark that made large photos).
    """
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return kb / 1024.0 if platform.system() != "Darwin" else kb / 2**20


def measured_job(job: Job, options: Options, task=None) -> dict:
    """:func:`~creator_nb.batch.job.run_job` (or ``task``), its record with ``peak_mb``: the process's peak resident memory so far."""
    rec = (task or run_job)(job, options)
    rec["peak_mb"] = _peak_mb()
    return rec


def _unexpected(job, exc, attempts, seconds=0.0) -> dict:
    from creator_nb.batch.job import blank_record

    return blank_record(job, error=type(exc).__name__, message=f"unexpected error: {exc}"[:500], hint=_BUG,
                   attempts=attempts, seconds=seconds)


def _serial(job, options, task=None):
    t0 = time.perf_counter()
    for attempt in (1, 2):
        try:
            rec = measured_job(job, options, task)
            rec["attempts"] = attempt
            return rec
        except Exception as exc:   # a bug: retried once, then reported (never stops the run)
            last = exc
    return _unexpected(job, last, 2, time.perf_counter() - t0)


def local_cluster(workers: int, memory_limit="auto"):
    """A local ``dask.distributed`` cluster of ``workers`` processes with one thread each, and its client.

    A task whose worker dies runs again on another, up to :data:`WORKER_DEATHS` times
    (``distributed.scheduler.allowed-failures``).

    Parameters
    ----------
    workers : int
    memory_limit : str or int
        Per worker, e.g. ``"2GB"``; ``"auto"`` shares the machine's memory between them.

    Returns
    -------
    distributed.Client
        ``client.cluster`` is the cluster; close both with ``client.close(); client.cluster.close()``
        (or use the client as a context manager and close the cluster after).
    """
    import dask
    from distributed import Client, LocalCluster

    if int(workers) < 1:
        raise BatchError(f"--workers {workers} is not a number of workers.", "Use --workers 1 or more.")
    import distributed  # noqa: F401  (loads its configuration)

    # Dask sets MALLOC_TRIM_THRESHOLD_=65536 in its workers: glibc then hands every freed block
    # back to the system, and the pipeline's large temporary arrays are paged in again at each
    # step (a job ran 1.4x slower than in this process); the thread limits (one BLAS thread per
    # worker process) stay.
    environ = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ", {}).items()
               if k != "MALLOC_TRIM_THRESHOLD_"}
    with dask.config.set({"distributed.scheduler.allowed-failures": WORKER_DEATHS,
                          "distributed.nanny.pre-spawn-environ": environ}):
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                               memory_limit=memory_limit, dashboard_address=":0",
                               silence_logs=logging.ERROR)
    return Client(cluster)


def connect(address: str, timeout: float = CONNECT_TIMEOUT):
    """A client of the Dask scheduler at ``address``; a :class:`BatchError` within ``timeout`` seconds if none answers."""
    from distributed import Client

    if "://" not in address:
        address = f"tcp://{address}"
    try:
        return Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise BatchError(f"no Dask scheduler answers at {address} (waited {timeout:g} s): {exc}".rstrip(". ")
                         + ".", "Start one (`dask scheduler`, then `dask worker ADDRESS` on each machine), "
                         "check the address and port, or leave out --scheduler to use this machine "
                         "(--workers N).") from None


def _killed_record(job, client) -> dict:
    from creator_nb.batch.job import blank_record

    try:
        lims = {w.get("memory_limit") for w in client.scheduler_info().get("workers", {}).values()}
        lim = next(iter(lims)) if len(lims) == 1 else None
        limit = f" of {lim / 2**30:.1f} GiB" if lim else ""
    except Exception:   # the scheduler is gone too: say it without the limit
        limit = ""
    msg, hint = _KILLED
    return blank_record(job, error="KilledWorker", message=msg.format(limit=limit), hint=hint,
                        attempts=WORKER_DEATHS + 1)


def _dask(jobs, options, client, on_record, task=None):
    from distributed import as_completed
    from distributed.client import FutureCancelledError

    futures = {}
    for i, job in enumerate(jobs):
        f = client.submit(measured_job, job, options, task, key=f"creator-nb-{i}-{os.getpid()}-{time.time_ns()}",
                          pure=False, retries=1)
        futures[f] = i
    for f in as_completed(list(futures)):
        i = futures[f]
        job = jobs[i]
        try:
            rec = f.result()
        except FutureCancelledError as exc:
            rec = _unexpected(job, exc, 1)
        except Exception as exc:
            name = type(exc).__name__
            if name == "KilledWorker":
                rec = _killed_record(job, client)
            else:
                rec = _unexpected(job, exc, 2)
        on_record(i, rec)
        f.release()


def _clean_temporaries(jobs):
    """Remove the temporary files a killed process left where outputs are written."""
    folders = {Path(j.output("glb")).parent for j in jobs}
    for d in folders:
        for tmp in d.glob(".tmp-*"):
            try:
                tmp.unlink()
            except OSError:
                pass


def _row(rec) -> dict:
    row = {k: rec.get(k, "") for k in ("input", "name", "status", "models", "vertices", "joints", "input_bytes",
                                       "error", "message", "hint", "attempts")}
    row["seconds"] = round(float(rec.get("seconds", 0.0)), 3)
    for s in STAGES:
        row[f"{s}_s"] = round(float(rec.get("stages", {}).get(s, 0.0)), 3)
    for f in FORMATS:
        row[f"{f}_bytes"] = rec.get("sizes", {}).get(f, "")
    return {c: row[c] for c in SUMMARY_COLUMNS}


def write_summary(summary: Summary, out_dir, options: Options | None = None) -> Summary:
    """Write ``summary.csv`` and ``summary.json`` in ``out_dir`` (atomically)."""
    out = Path(out_dir)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(SUMMARY_COLUMNS), lineterminator="\n")
    w.writeheader()
    for rec in summary.records:
        w.writerow(_row(rec))
    summary.csv_path = write_atomic(out / "summary.csv", buf.getvalue(), ExportError)
    doc = dict(options=options.as_dict() if options else None, seconds=summary.seconds, workers=summary.workers,
               cpu_seconds=summary.cpu_seconds,
               worker_peak_mb=summary.worker_peak_mb,
               counts={s: summary.count(s) for s in ("done", "skipped", "failed")}, records=summary.records)
    summary.json_path = write_atomic(out / "summary.json", json.dumps(doc, indent=1, default=str), ExportError)
    return summary


def _progress_bar(total):
    from tqdm.auto import tqdm

    bar = tqdm(total=total, unit="file", desc="convert", dynamic_ncols=True)

    def show(rec, counts):
        bar.set_postfix(done=counts["done"] + counts["skipped"], failed=counts["failed"], left=counts["left"],
                        refresh=False)
        bar.update(1)
        if rec["status"] == "failed":
            bar.write(f"failed: {rec['input']}: {rec['message']}")
        if counts["left"] == 0:
            bar.close()
    return show


def run_batch(jobs, options: Options, out_dir, *, resume=False, workers=0, scheduler=None, client=None,
              memory_limit="auto", progress=True, summary=True, task=None) -> Summary:
    """Convert every job's photo; one bad input never stops the run.

    Parameters
    ----------
    jobs : list of Job
        From :func:`creator_nb.batch.inputs.find_inputs`.
    options : Options
        From :func:`creator_nb.batch.job.options_from`.
    out_dir : str or os.PathLike
        Where the summary goes (checked to be writable first).
    resume : bool
        Skip inputs whose outputs are there for the same input bytes and options.
    workers : int
        0: run here, one input after the other. N >= 1: a local Dask cluster of N processes.
    scheduler : str, optional
        The address of a running Dask scheduler (``tcp://host:8786``); its workers need
        creator_nb installed and must see the input and output paths.
    client : distributed.Client, optional
        An existing client to run on (e.g. of :func:`local_cluster`); it is not closed.
    memory_limit : str or int
        Per worker of a local cluster (``"2GB"``, ``"auto"``).
    progress : bool or callable(record, counts)
        True: a tqdm bar (a widget in Jupyter) with the files done, failed and left.
        ``counts`` is ``{"done", "skipped", "failed", "left"}``.
    summary : bool
        Write ``summary.csv`` and ``summary.json`` in ``out_dir``.
    task : callable(job, options) -> dict, optional
        What each job runs (default :func:`creator_nb.batch.job.run_job`); it must return such
        a record and be importable (or picklable) on the workers.

    Returns
    -------
    Summary

    Raises
    ------
    BatchError
        The output folder cannot be written, the scheduler does not answer, or bad
        ``workers``; nothing has run then.
    """
    jobs = list(jobs)
    check_writable(out_dir)
    for d in {Path(j.out_dir) for j in jobs}:
        check_writable(d)
    if workers and scheduler:
        raise BatchError("--workers and --scheduler were both given.",
                         "Use --workers N for this machine, or --scheduler ADDRESS for a running cluster.")
    show = _progress_bar(len(jobs)) if progress is True else (progress or None)
    t0 = time.perf_counter()
    records = [None] * len(jobs)
    counts = {"done": 0, "skipped": 0, "failed": 0, "left": len(jobs)}

    def on_record(i, rec):
        records[i] = rec
        counts[rec["status"]] += 1
        counts["left"] -= 1
        if show is not None:
            show(rec, dict(counts))

    todo = []
    for i, job in enumerate(jobs):
        old = finished(job, options) if resume else None
        if old is not None:
            on_record(i, {**old, "status": "skipped"})
        else:
            todo.append(i)
    res = Summary(records=records)
    own = None
    if todo and (workers or scheduler) and client is None:   # a start error: nothing has run
        client = own = connect(scheduler) if scheduler else local_cluster(workers, memory_limit)
    try:
        if todo and client is not None:
            res.dashboard = client.dashboard_link or ""
            sub = [jobs[i] for i in todo]
            cpu0 = client.run(_cpu_s)
            _dask(sub, options, client, lambda k, rec: on_record(todo[k], rec), task)
            cpu1 = client.run(_cpu_s)
            res.cpu_seconds = float(sum(v - cpu0.get(w, 0.0) for w, v in cpu1.items() if v >= cpu0.get(w, 0.0)))
            peaks = client.run(_peak_mb)
            res.worker_peak_mb = [float(v) for v in peaks.values()]
            res.workers = len(peaks)
        else:
            cpu0 = _cpu_s()
            for i in todo:
                on_record(i, _serial(jobs[i], options, task))
            res.cpu_seconds = _cpu_s() - cpu0
            res.worker_peak_mb = [_peak_mb()]
    finally:
        if own is not None:
            cluster = getattr(own, "cluster", None)
            own.close()
            if cluster is not None and not scheduler:
                cluster.close()
        _clean_temporaries(jobs)
        res.seconds = time.perf_counter() - t0
        if any(r is None for r in records):      # interrupted: what did not run says so
            from creator_nb.batch.job import blank_record
            for i, r in enumerate(records):
                if r is None:
                    records[i] = blank_record(jobs[i], status="not run", message="the run was interrupted",
                                         hint="Run again with --resume to do what is left.")
        if summary:
            write_summary(res, out_dir, options)
    return res
