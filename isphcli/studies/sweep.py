"""``isph sweep``: every case of a study, in local worker processes or on a Dask distributed cluster.

Both ways are one code path: a ``dask.distributed.Client`` on a ``LocalCluster`` (``--jobs`` worker
processes, one thread each) or on the scheduler at ``--scheduler``; one task per case, each calling
``run_case``, which writes the case's run file itself. The output directory::

    DIR/
      runs/<case_id>/config.yaml     the case's resolved config (every default filled in)
      runs/<case_id>/run.nc          its run file
      runs/<case_id>/run.ckpt.npz    its checkpoint, while the case is unfinished
      sweep.json                     what happened to every case (status, reason, wall time, ...)
      study.nc                       the run files' body series stacked along `case` (assemble.py)

A rerun skips a case whose run file is complete (status ``completed``) with the same ``config_hash`` as
the newly resolved config; it reruns changed and failed cases, and resumes interrupted ones from their
checkpoint. With ``--scheduler`` the workers must see DIR under the same path (a shared file system).
"""

from __future__ import annotations

import datetime as _dt
import fcntl
import json
import logging
import math
import os
import signal
import sys
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .. import __version__
from ..config.errors import ConfigError
from ..config.identity import config_hash, resolved_yaml, run_identity, stored_state_hash
from ..config.models import CaseConfig
from ..config.study import Study
from ..output.atomic import write_text_atomic
from ..record import WRITE_FAILED, FrameSinkError, resumable
from .assemble import assemble_study, sample_metadata
from .layout import CONFIG_FILE, RUN_FILE, read_summary, summary_path

LOCK_FILE = ".sweep.lock"
DEFAULT_CHECKPOINT_EVERY_S = 600.0
_STOP_POLL_S = 1.0


def default_output_dir(study: Study) -> Path:
    """``studies/out/<study name>`` beside the study file."""
    return study.path.resolve().parent / "out" / study.name


# --------------------------------------------------------------------------------------- one case


class _StopFlag:
    """``should_stop`` for a case: the sweep's dask Event, polled at most once a second."""

    def __init__(self, event_name: str | None):
        self._event = None
        self._last = 0.0
        self._set = False
        if event_name:
            try:
                from distributed import Event, get_worker

                get_worker()
                self._event = Event(event_name)
            except (ImportError, ValueError):
                self._event = None  # not inside a dask worker: nothing can ask this case to stop

    def wait(self, timeout_s: float) -> bool:
        """Block until the sweep asks to stop (or ``timeout_s`` passes); from then on the flag is set."""
        if not self._set and self._event is not None:
            self._set = bool(self._event.wait(timeout_s))
        return self._set

    def __call__(self) -> bool:
        if self._set or self._event is None:
            return self._set
        now = time.monotonic()
        if now - self._last >= _STOP_POLL_S:
            self._last = now
            try:
                self._set = bool(self._event.is_set())
            except Exception:  # scheduler gone: keep going; the result will be written locally
                pass
        return self._set


TEST_SIGNAL_ENV = "ISPH_SWEEP_TEST_SIGNAL"
_TEST_SIGNALS = {"INT": signal.SIGINT, "KILL": signal.SIGKILL}


def _test_signal_hook(case_id: str, stop: _StopFlag):
    """For tests: ``ISPH_SWEEP_TEST_SIGNAL=CASE_ID:STEP:INT|KILL`` makes case CASE_ID, once it has taken STEP
    steps, send SIGINT or SIGKILL to its process group (the sweep and its local workers), as a Ctrl-C on the
    terminal or a kill -9 of the sweep would, at a known step rather than at a moment a test guesses. After
    INT the case waits for the sweep's stop request to reach it, so it stops at that step on any machine.
    Returns the ``progress`` callback for ``run_simulation`` (None when the variable names another case)."""
    spec = os.environ.get(TEST_SIGNAL_ENV)
    if not spec:
        return None
    target, at_step, name = spec.rsplit(":", 2)
    if target != case_id:
        return None
    at_step, sig, fired = int(at_step), _TEST_SIGNALS[name], []

    def progress(info) -> None:
        if fired or info.step < at_step:
            return
        fired.append(info.step)
        os.killpg(os.getpgrp(), sig)
        if sig == signal.SIGINT:
            stop.wait(timeout_s=300.0)

    return progress


def _failed_record(config: CaseConfig, reason: str):
    import numpy as np

    from ..record import RunRecord

    record = RunRecord(body_names=[b.name for b in config.bodies], particle_phase=np.zeros(0, np.int8),
                       particle_body=np.zeros(0, np.int32))
    record.status = f"failed: {reason}"
    return record


def run_case(case_dir, resolved_yaml_text: str, *, threads: int | dict | None = None,
             stop_event: str | None = None, checkpoint_every_s: float | None = DEFAULT_CHECKPOINT_EVERY_S) -> dict:
    """Run one case of a sweep in ``case_dir`` and write ``case_dir/run.nc``; returns a summary dict.

    ``resolved_yaml_text`` is the case's resolved config. ``threads``: numba threads for this case (an
    int, or a mapping of dask worker address to int). An interrupted case is resumed from
    ``case_dir/run.ckpt.npz`` when that checkpoint is of the same config. Never raises for a failing
    case: the failure is in the summary and, where possible, in the run file.
    """
    from ..output import checkpoint as ckpt
    from ..output.runfile import write_run_file
    from ..output.stream import RunFileStream

    case_dir = Path(case_dir)
    started = time.perf_counter()
    summary = {"case_dir": str(case_dir), "status": "failed: not started", "resumed_from_step": None,
               "host": os.uname().nodename, "pid": os.getpid()}
    config = stream = None
    try:
        config = CaseConfig.model_validate(yaml.safe_load(resolved_yaml_text))
        import numba

        n = threads
        if isinstance(threads, dict):
            try:
                from distributed import get_worker

                n = threads.get(get_worker().address)
            except (ImportError, ValueError):
                n = None
        if n:
            numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))
        summary["threads"] = int(numba.get_num_threads())

        from ..simulation import run_simulation

        checkpoint = case_dir / ckpt.checkpoint_path_for(RUN_FILE).name
        stream = RunFileStream(case_dir / RUN_FILE, config)  # the run file grows at run.nc.part, renamed when done
        resume = None
        if checkpoint.exists():
            try:
                state = ckpt.load_checkpoint(checkpoint)
                ckpt.check_matches(state, config, checkpoint)
                stream.check_resume(state)  # the frames it counts as written are still on disk
                resume = state  # loaded and checked once; run_simulation takes it as it is
                summary["resumed_from_step"] = int(state.loop.step)
            except ckpt.CheckpointError as exc:
                summary["note"] = f"checkpoint not used: {exc}"
                checkpoint.unlink(missing_ok=True)
        stop = _StopFlag(stop_event)
        hook = _test_signal_hook(case_dir.name, stop)
        record = run_simulation(config, should_stop=stop, checkpoint_path=checkpoint,
                                checkpoint_every_s=checkpoint_every_s, resume_from=resume, sink=stream,
                                progress=hook, progress_interval_s=0.0 if hook else 0.5)
    except Exception as exc:  # a bug or an unexpected error in this case must not stop the others
        reason = f"error: {type(exc).__name__}: {exc}"
        summary.update(status=f"failed: {reason}", wall_time_s=time.perf_counter() - started)
        if config is not None:
            try:
                if stream is not None and stream.record is not None:  # it had started: keep what it wrote
                    stream.record.status = f"failed: {reason}"
                    stream.finish(stream.record)
                else:
                    write_run_file(_failed_record(config, reason), config, case_dir / RUN_FILE)
                summary["run_file"] = str(case_dir / RUN_FILE)
            except Exception as write_exc:
                summary["note"] = f"no run file written: {write_exc}"
                if stream is not None:
                    stream.close()
        return summary
    summary.update(status=record.status, steps=int(record.steps), wall_time_s=float(record.wall_time_s),
                   final_time=float(record.time[-1]) if record.time else None, run_file=str(case_dir / RUN_FILE))
    try:
        stream.finish(record)
    except FrameSinkError as exc:  # the disk is still full: what was written stays in run.nc.part
        stream.close()  # else HDF5 holds it open in this worker, and the case's next run cannot recreate it
        summary.update(run_file=None, note=f"run file not finished: {exc}")
    if not resumable(record.status):
        checkpoint.unlink(missing_ok=True)  # a failed case starts afresh next time
    if record.status.startswith(WRITE_FAILED):
        summary["kept"] = [str(p) for p in (case_dir / RUN_FILE, stream.part, checkpoint) if p.exists()]
        how = ("fix the cause (free space, quota, the device), then run the sweep again: the case continues from "
               + ("its checkpoint" if checkpoint.exists() else "the start"))
        summary["note"] = f"{summary['note']}; {how}" if summary.get("note") else how
    return summary


# ----------------------------------------------------------------------------------------- the plan


@dataclass
class PlannedCase:
    case_id: str
    directory: Path
    config: CaseConfig
    yaml_text: str
    hash: str
    action: str  # "skip" | "run" | "resume" | "rerun"
    why: str = ""
    previous: dict = field(default_factory=dict)


def _existing_state(run_path: Path) -> tuple[str | None, str | None]:
    """(status, config_hash) of an existing run file; (None, None) when there is none or it is unreadable."""
    from ..output.runfile import RunFileError, read_run_file

    if not run_path.exists():
        return None, None
    try:
        with read_run_file(run_path) as ds:
            status, digest = str(ds.attrs.get("status")), str(ds.attrs.get("config_hash", ""))
            # a run of an earlier version counts as unchanged when its config, with the keys added since
            # at their defaults, is the case's
            return status, stored_state_hash(str(ds.attrs.get("config", "")), digest)
    except RunFileError:
        return "unreadable", None


def plan(study: Study, out_dir: Path) -> list[PlannedCase]:
    from ..output.checkpoint import checkpoint_path_for

    planned = []
    for case in study.cases:
        config = run_identity(case.config)  # the sweep decides where the run file goes
        text = resolved_yaml(config)
        digest = config_hash(config)
        directory = out_dir / "runs" / case.case_id
        status, old_hash = _existing_state(directory / RUN_FILE)
        has_checkpoint = (directory / checkpoint_path_for(RUN_FILE).name).exists()
        if status == "completed" and old_hash == digest:
            action, why = "skip", "complete, config unchanged"
        elif status is None:
            action, why = ("resume", "checkpoint found") if has_checkpoint else ("run", "new")
        elif status == "completed":
            action, why = "rerun", "config changed"
        elif status == "interrupted" and old_hash == digest and has_checkpoint:
            action, why = "resume", "interrupted"
        else:
            action, why = "rerun", status if old_hash in (None, digest) else f"{status}; config changed"
        planned.append(PlannedCase(case.case_id, directory, config, text, digest, action, why))
    return planned


def _prepare(case: PlannedCase) -> None:
    case.directory.mkdir(parents=True, exist_ok=True)
    for stale in case.directory.glob(".*.tmp"):  # left by a killed writer; the lock says nobody writes now
        stale.unlink(missing_ok=True)
    target = case.directory / CONFIG_FILE
    if not target.exists() or target.read_text(encoding="utf-8") != case.yaml_text:
        write_text_atomic(target, case.yaml_text)


# --------------------------------------------------------------------------------------- the cluster


class _IgnoreInterrupt:
    """Worker plugin of the local cluster: Ctrl-C on the terminal reaches the whole process group; the
    workers leave it to the sweep, which asks every running case to stop and keep its state."""

    name = "isph-ignore-sigint"

    def setup(self, worker):
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


LOCAL_FREE_PORT = "127.0.0.1:0"


def _local_client(jobs: int):
    from distributed import Client, LocalCluster, WorkerPlugin

    # the scheduler serves HTTP even without a dashboard, on port 8787 unless told otherwise; a free local port
    # keeps two sweeps on one machine from colliding (the second one warned and moved)
    cluster = LocalCluster(processes=True, n_workers=jobs, threads_per_worker=1, dashboard_address=LOCAL_FREE_PORT,
                           silence_logs=logging.ERROR)
    client = Client(cluster)
    plugin = type("IgnoreInterrupt", (_IgnoreInterrupt, WorkerPlugin), {})()
    client.register_plugin(plugin)
    return client, cluster


def _threads_by_worker(client) -> dict:
    """numba threads per case on each worker: the host's cores shared among the worker threads on it."""
    info = client.scheduler_info(n_workers=-1)["workers"] if _accepts_n_workers(client) else \
        client.scheduler_info()["workers"]
    cores = client.run(os.cpu_count)
    per_host: dict[str, int] = {}
    for addr, w in info.items():
        per_host[w.get("host", addr)] = per_host.get(w.get("host", addr), 0) + int(w.get("nthreads", 1))
    return {addr: max(1, (cores.get(addr) or 1) // max(1, per_host[w.get("host", addr)]))
            for addr, w in info.items()}


def _accepts_n_workers(client) -> bool:
    import inspect

    try:
        return "n_workers" in inspect.signature(client.scheduler_info).parameters
    except (TypeError, ValueError):
        return False


# ------------------------------------------------------------------------------------------ progress


class SweepMonitor:
    """Cases done / running / failed and an ETA on standard error: a live line on a terminal, plain
    lines (one per finished case) otherwise."""

    def __init__(self, total: int, slots: int, skipped: int, quiet: bool = False):
        from rich.console import Console

        self.console = Console(stderr=True, highlight=False)
        self.live = not quiet and self.console.is_terminal
        self.total, self.slots, self.skipped = total, max(1, slots), skipped
        self.done = self.failed = self.running = 0
        self.started = time.monotonic()
        self.case_times: list[float] = []
        self._status = None

    def line(self, text: str) -> None:
        self.console.print(text, markup=False, highlight=False, soft_wrap=True)

    def eta_s(self) -> float:
        remaining = self.total - self.skipped - self.done - self.failed
        if remaining <= 0:
            return 0.0
        if not self.case_times:
            return math.inf
        mean = sum(self.case_times) / len(self.case_times)
        return mean * math.ceil(remaining / self.slots)

    def text(self) -> str:
        from ..progress import format_duration

        return (f"isph sweep: {self.done + self.skipped}/{self.total} done ({self.skipped} skipped), "
                f"{self.running} running, {self.failed} failed, ETA {format_duration(self.eta_s())}")

    def __enter__(self):
        if self.live:
            self._status = self.console.status(self.text())
            self._status.start()
        return self

    def __exit__(self, *exc):
        if self._status is not None:
            self._status.stop()
        return False

    def update(self, running: int) -> None:
        self.running = running
        if self._status is not None:
            self._status.update(self.text())

    def finished(self, case_id: str, summary: dict, wall_s: float) -> None:
        from ..progress import format_duration

        ok = summary.get("status") == "completed"
        self.running = max(0, self.running - 1)
        if ok:
            self.done += 1
        else:
            self.failed += 1
        # the case's own wall time (from submission it would include its time in the queue)
        own = summary.get("wall_time_s")
        self.case_times.append(float(own) if isinstance(own, (int, float)) and own > 0 else wall_s)
        steps = summary.get("steps")
        resumed = summary.get("resumed_from_step")
        extra = f", resumed from step {resumed}" if resumed is not None else ""
        self.line(f"isph sweep: {case_id}: {summary.get('status')}"
                  + (f" ({steps:,} steps, {format_duration(summary.get('wall_time_s'))}{extra})" if steps else "")
                  + f"; {self.text().removeprefix('isph sweep: ')}")
        if summary.get("kept") is not None:  # a write failed: say what is left and how to go on
            self.line(f"isph sweep: {case_id}: kept: {', '.join(summary['kept']) or 'nothing'}; {summary.get('note')}")


# ------------------------------------------------------------------------------------------ the sweep


@dataclass
class SweepResult:
    out_dir: Path
    summaries: dict
    failed: list[str]
    interrupted: bool
    study_file: Path | None


class SweepLocked(Exception):
    pass


def _write_summary(out_dir: Path, study: Study, cases: dict) -> None:
    doc = {
        "study": study.name,
        "study_file": str(study.path.resolve()),
        "base": str(study.base_path),
        "varied_keys": study.varied_keys,
        "sample_time": study.config.sample_time,
        "reference": study.config.reference,
        "sample": sample_metadata(study),
        "case_order": [c.case_id for c in study.cases],
        "isph_version": __version__,
        "updated": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "cases": cases,
    }
    try:
        write_text_atomic(summary_path(out_dir), json.dumps(doc, indent=2, default=str) + "\n")
    except OSError as exc:  # the run files are what matters; the next write (or rerun) brings the summary back
        print(f"isph sweep: could not write {summary_path(out_dir)}: {exc.strerror or exc}", file=sys.stderr)


def sweep(study: Study, out_dir: Path, *, jobs: int | None = None, scheduler: str | None = None,
          checkpoint_every_s: float | None = DEFAULT_CHECKPOINT_EVERY_S, quiet: bool = False,
          threads: int | None = None) -> SweepResult:
    """Run every case of ``study`` that needs running; write sweep.json and study.nc. See the module doc.
    ``threads``: numba threads per case; default the host's cores shared among its workers."""
    out_dir = Path(out_dir).resolve()  # workers of a remote cluster get absolute paths
    (out_dir / "runs").mkdir(parents=True, exist_ok=True)
    lock = open(out_dir / LOCK_FILE, "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        lock.close()
        raise SweepLocked(f"{out_dir}: another isph sweep is writing this directory") from None
    try:
        return _sweep_locked(study, out_dir, jobs, scheduler, checkpoint_every_s, quiet, threads)
    finally:
        fcntl.flock(lock, fcntl.LOCK_UN)
        lock.close()


def _sweep_locked(study, out_dir, jobs, scheduler, checkpoint_every_s, quiet, threads_per_case=None) -> SweepResult:
    for stale in out_dir.glob(".*.tmp"):  # a summary or study file half-written by a killed sweep; we hold the lock
        stale.unlink(missing_ok=True)
    planned = plan(study, out_dir)
    previous = read_summary(out_dir).get("cases", {})
    cases = {c.case_id: dict(previous.get(c.case_id, {})) for c in planned}
    todo = [c for c in planned if c.action != "skip"]
    for c in planned:
        _prepare(c)
        cases[c.case_id].update(directory=str(c.directory), config_hash=c.hash, action=c.action, why=c.why)
        if c.action == "skip":
            cases[c.case_id]["status"] = "completed"
        else:
            cases[c.case_id].update(status="queued", reason=None)
    _write_summary(out_dir, study, cases)

    cores = os.cpu_count() or 1
    jobs = jobs or cores
    n_skip = len(planned) - len(todo)
    interrupted = False
    if todo:
        monitor = SweepMonitor(len(planned), jobs, n_skip, quiet=quiet)
        where = f"scheduler {scheduler}" if scheduler else f"{jobs} local worker process(es)"
        monitor.line(f"isph sweep: study {study.name!r}: {len(planned)} case(s), {len(todo)} to run "
                     f"({sum(c.action == 'resume' for c in todo)} resumed), {n_skip} skipped, on {where} -> {out_dir}")
        interrupted = _run_on_cluster(todo, cases, study, out_dir, jobs, scheduler, checkpoint_every_s, monitor,
                                      threads_per_case)
    elif not quiet:
        print(f"isph sweep: study {study.name!r}: all {len(planned)} case(s) complete and unchanged -> {out_dir}",
              file=sys.stderr)
    study_file = None
    try:
        study_file = assemble_study(out_dir, study=study)
    except Exception as exc:  # the run files are what matters; say why the combined file is missing
        print(f"isph sweep: could not write {out_dir / 'study.nc'}: {exc}", file=sys.stderr)
    failed = [cid for cid, c in cases.items() if c.get("status") != "completed"]
    return SweepResult(out_dir, cases, failed, interrupted, study_file)


def _run_on_cluster(todo, cases, study, out_dir, jobs, scheduler, checkpoint_every_s, monitor,
                    threads_per_case=None) -> bool:
    from distributed import Client, Event, as_completed

    stop_name = f"isph-stop-{uuid.uuid4().hex}"
    stop_requested = threading.Event()
    abandon = threading.Event()

    def handle(signum, frame):
        if stop_requested.is_set():
            abandon.set()
            return
        stop_requested.set()

    previous = {sig: signal.signal(sig, handle) for sig in (signal.SIGINT, signal.SIGTERM)}
    client = cluster = None
    try:
        if scheduler:
            try:
                client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise ConfigError("--scheduler", "", f"cannot reach the Dask scheduler at {scheduler}: {exc}",
                                  hint="give the address a `dask scheduler` prints, e.g. tcp://host:8786") from None
            threads = threads_per_case if threads_per_case is not None else _threads_by_worker(client)
            monitor.slots = max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()))
        else:
            client, cluster = _local_client(jobs)
            threads = threads_per_case if threads_per_case is not None else max(1, (os.cpu_count() or 1) // jobs)
        stop_event = Event(stop_name, client=client)
        futures = {}
        submitted = {}
        for c in todo:
            key = f"isph-case-{c.case_id}-{uuid.uuid4().hex[:8]}"
            fut = client.submit(run_case, str(c.directory), c.yaml_text, threads=threads, stop_event=stop_name,
                                checkpoint_every_s=checkpoint_every_s, key=key, pure=False)
            futures[fut] = c
            submitted[c.case_id] = time.monotonic()
        pending = set(futures)
        seq = as_completed(list(futures), with_results=False)
        told = False
        with monitor:
            while pending:
                if stop_requested.is_set() and not told:
                    told = True
                    monitor.line("isph sweep: stop requested; running cases write a checkpoint and their run file "
                                 "(Ctrl-C again abandons them)")
                    stop_event.set()
                    try:  # cases not started yet are left for the next sweep
                        started = {k for ks in client.processing().values() for k in ks}
                        for f in pending:
                            if f.key not in started:
                                f.cancel()
                    except Exception:
                        pass  # they start, see the stop request at once and keep a checkpoint at t = 0
                if abandon.is_set():
                    monitor.line("isph sweep: abandoned; rerun the sweep to finish")
                    break
                batch = seq.next_batch(block=False) if seq.has_ready() else []
                for fut in batch:
                    pending.discard(fut)
                    c = futures[fut]
                    summary = _result_of(fut)
                    wall = time.monotonic() - submitted[c.case_id]
                    entry = cases[c.case_id]
                    status = summary.get("status", "failed: unknown")
                    if status == "cancelled":
                        entry.update(status="interrupted", reason="not started: the sweep was stopped")
                        continue
                    entry.update(summary, status=status,
                                 reason=status.partition(": ")[2] if status.startswith("failed") else None,
                                 finished=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
                    monitor.finished(c.case_id, summary, wall)
                    _write_summary(out_dir, study, cases)
                try:
                    processing = client.processing()
                    keys = {f.key for f in pending}
                    # a worker may hold a queued task beside the one it runs: count at most its threads
                    nthreads = client.nthreads()
                    running = sum(min(sum(1 for k in ks if k in keys), nthreads.get(w, 1))
                                  for w, ks in processing.items())
                except Exception:
                    running = min(len(pending), jobs)
                monitor.update(running)
                if pending:
                    time.sleep(0.2)
        for f in pending:
            cases[futures[f].case_id].update(status="interrupted", reason="the sweep was abandoned")
        _write_summary(out_dir, study, cases)
        return stop_requested.is_set()
    finally:
        for sig, h in previous.items():
            signal.signal(sig, h)
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def _result_of(fut) -> dict:
    if fut.cancelled() or fut.status == "cancelled":
        return {"status": "cancelled"}
    try:
        return fut.result()
    except Exception as exc:  # the worker died (KilledWorker), could not import isph, ...
        return {"status": f"failed: worker error: {type(exc).__name__}: {exc}"}


__all__ = ["run_case", "sweep", "plan", "default_output_dir", "SweepResult", "SweepLocked", "read_summary"]
