"""Checkpoints: the complete state of a running simulation, to continue it later as if never stopped.

A checkpoint holds every numpy array of the step solver (particles, masses, body state, the pressure of
the previous step used for the warm start, the work arrays the next time step reads, the neighbour list
with its reference positions), the state of the linear solvers (the pressure solve's AMG hierarchy as
the flat arrays of its compiled V-cycle, so that the continued run uses the same preconditioner as the
uninterrupted one), the loop state (step counter, time, next sample and frame times, last Δt) and the
record sampled so far: the body samples and the frame times, and the particle frames only where the run
keeps them in memory (``KeepFrames``). Frames streamed to the run file (``output/stream.py``) are on disk
when the checkpoint is written, and the checkpoint counts them (``RunRecord.frames_streamed``) instead of
holding them, so its size does not grow with the film. It is one ``.npz`` file of plain numeric arrays and
a JSON header, written under a temporary name and renamed when complete. It holds no pickled object, and
a file that does is refused: loading never runs code from the file.

A completed ``isph run`` keeps a final checkpoint (``run_simulation(final_checkpoint=True)``), from which the run
continues to a later ``time.end`` bitwise as one run straight through; a continuation may change only
``CONTINUATION_KEYS`` (``check_continuation``). It holds the last state a longer run passes through as well,
so it is written at the end, or, when the last steps aimed at the end between two samples, at the sample
or frame time before them (``LoopState.off_schedule``).
"""

from __future__ import annotations

import dataclasses
import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..record import RunRecord
from .atomic import atomic_path

# 4 says whether the steps aimed at the end time (off_schedule) and the first CFL step; 3 may count frames
# streamed to the run file; 1 stored the AMG hierarchy pickled and is refused
FORMAT = 4
READS = (2, 3, 4)  # a format-2 checkpoint holds all its frames: it resumes as one that streamed none
# what a continued run may change (``isph run --resume CKPT --set time.end=T``): none of it changes the steps
# up to the checkpoint's time, so the continued run is bitwise the run straight through. time.interval and
# time.frame_interval are not among them: the steps land on the sample and frame times.
CONTINUATION_KEYS = ("time.end", "time.max_steps", "output.path", "output.compression", "title")
CHECKPOINT_SUFFIX = ".ckpt.npz"

# RunRecord fields that are lists of per-sample values (scalars or arrays)
_RECORD_SERIES = [f.name for f in dataclasses.fields(RunRecord)
                  if f.name not in ("body_names", "particle_phase", "particle_body", "attrs", "status", "steps",
                                    "wall_time_s", "compile_time_s", "phase_times_s")]


class CheckpointError(Exception):
    """A checkpoint that is missing, unreadable, of another format or for another config; names the file."""


def checkpoint_path_for(run_path: str | os.PathLike) -> Path:
    """``out/run.nc`` -> ``out/run.ckpt.npz``: the checkpoint beside its run file."""
    run_path = Path(run_path)
    name = run_path.name[:-3] if run_path.name.endswith(".nc") else run_path.name
    return run_path.with_name(name + CHECKPOINT_SUFFIX)


def run_path_for(checkpoint: str | os.PathLike) -> Path:
    """Inverse of ``checkpoint_path_for``."""
    checkpoint = Path(checkpoint)
    name = checkpoint.name
    name = name[: -len(CHECKPOINT_SUFFIX)] if name.endswith(CHECKPOINT_SUFFIX) else checkpoint.stem
    return checkpoint.with_name(name + ".nc")


@dataclass
class LoopState:
    """What the run loop of ``run_simulation`` needs besides the solver to take the next step."""

    t: float
    step: int
    next_sample: float
    next_frame: float
    dt: float
    wall_time_s: float  # wall time spent so far, over all earlier segments
    first_step_s: float | None = None
    second_step_s: float | None = None
    timer_totals: dict = field(default_factory=dict)
    first_projection: float | None = None  # the step count projected at the first step (time.max_step_factor)
    first_dt_cfl: float | None = None  # the CFL step of the first step, to project to a continued run's end
    # whether the steps so far aimed at the end time between two samples (then a run to a later end differs from
    # here on); None: a checkpoint of an earlier format (``off_schedule`` tells from its loop state)
    off_schedule: bool | None = None


@dataclass
class Checkpoint:
    config_yaml: str
    config_hash: str
    loop: LoopState
    record: RunRecord
    arrays: dict  # "solver.x0", "p.x", "bodies.ref_x", "nl.index", ...
    solver_state: dict  # "pressure" / "viscous" -> dict of the linear solver's kept state
    scalars: dict  # solver and neighbour-list scalars (iteration counts, builds)


def _state_config(config):
    """The config with what does not change the computed state cleared: the run file's path."""
    return config.model_copy(update={"output": config.output.model_copy(update={"path": None})})


def resolved_text(config) -> str:
    from ..config.loading import resolved_yaml

    return resolved_yaml(_state_config(config))


def state_hash(config) -> str:
    """Hash of the resolved config without ``output.path``: two configs with the same hash compute the same run."""
    from ..config.loading import config_hash

    return config_hash(_state_config(config))


def check_matches(checkpoint: "Checkpoint", config, path) -> None:
    """``CheckpointError`` unless ``checkpoint`` was written by a run of ``config`` (up to ``output.path``).
    A checkpoint of an earlier version matches when its stored config, with the keys added since at their
    defaults, is ``config``."""
    from ..config.loading import read_resolved

    expected = state_hash(config)
    if checkpoint.config_hash == expected:
        return
    stored = read_resolved(checkpoint.config_yaml)
    if stored is None or state_hash(stored) != expected:
        raise CheckpointError(f"{path}: the checkpoint is of another config (config_hash "
                              f"{checkpoint.config_hash[:12]}…, this config {expected[:12]}…); "
                              f"resume it with the config stored in it, or start afresh")


def _flat(node, prefix=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _flat(v, f"{prefix}{k}.")
    elif isinstance(node, list) and node and all(isinstance(v, dict) for v in node):
        for i, v in enumerate(node):
            yield from _flat(v, f"{prefix}{i}.")
    else:
        yield prefix[:-1], node


def changed_keys(before, after) -> list[tuple[str, object, object]]:
    """The dotted keys whose values differ between two configs: (key, before, after), in the models' order."""
    a, b = dict(_flat(before.model_dump(mode="json"))), dict(_flat(after.model_dump(mode="json")))
    return [(k, a.get(k), b.get(k)) for k in dict.fromkeys([*a, *b]) if a.get(k) != b.get(k)]


def off_schedule(checkpoint: "Checkpoint") -> bool:
    """Whether the run's steps up to the checkpoint aimed at its end time between two samples (a run to a
    later end took other steps). Told by a checkpoint of format 4; for an earlier one, from its loop state:
    inside an interval whose next sample and frame lie beyond the end."""
    from ..config.loading import read_resolved

    loop = checkpoint.loop
    if loop.off_schedule is not None:
        return bool(loop.off_schedule)
    stored = read_resolved(checkpoint.config_yaml)
    if stored is None:
        return True
    at_boundary = loop.t == 0.0 or (checkpoint.record.time and checkpoint.record.time[-1] == loop.t)
    return stored.time.end < min(loop.next_sample, loop.next_frame) and not at_boundary


def check_continuation(checkpoint: "Checkpoint", config, path) -> list[str]:
    """The keys in which ``config`` continues the run of ``checkpoint`` differently (``CONTINUATION_KEYS``
    only, e.g. a later ``time.end``); ``CheckpointError`` naming the key for any other difference, for an end
    before the checkpoint's time and for a new end after steps aimed at the old one."""
    from ..config.loading import read_resolved

    if checkpoint.config_hash == state_hash(config):
        return []
    stored = read_resolved(checkpoint.config_yaml)
    if stored is None:
        raise CheckpointError(f"{path}: the checkpoint is of another config, which this version cannot read "
                              f"(config_hash {checkpoint.config_hash[:12]}…); start afresh")
    changes = changed_keys(_state_config(stored), _state_config(config))
    refused = [c for c in changes if c[0] not in CONTINUATION_KEYS]
    if refused:
        text = "; ".join(f"{k} is {a!r} there and {b!r} here" for k, a, b in refused)
        raise CheckpointError(
            f"{path}: the checkpoint is of another config: {text}. A continued run may change only "
            f"{', '.join(CONTINUATION_KEYS)} (allowed keys); anything else changes the steps already taken "
            f"(time.interval and time.frame_interval too: the steps land on the sample times): run it afresh "
            f"with the new value, or resume it with the config stored in it")
    keys = [k for k, _, _ in changes]
    if "time.end" in keys and checkpoint.loop is not None:
        t = checkpoint.loop.t
        if config.time.end < t:
            raise CheckpointError(f"{path}: time.end = {config.time.end:g} is before the checkpoint's time "
                                  f"t = {t:.9g} (allowed: time.end ≥ {t:.9g})")
        if off_schedule(checkpoint):
            raise CheckpointError(
                f"{path}: time.end: the checkpoint (t = {t:.9g}) was written after the run's steps began to aim at "
                f"its end time {stored.time.end:g} between two samples, where a run to a later end takes other "
                f"steps; continue from the final checkpoint a completed isph run keeps, or run afresh")
    return keys


def config_of(checkpoint: "Checkpoint"):
    """The resolved config stored in ``checkpoint``."""
    import yaml

    from ..config.models import CaseConfig

    return CaseConfig.model_validate(yaml.safe_load(checkpoint.config_yaml))


# the step solver's linear solvers, by checkpoint name (an attribute is None where the config does not use that solver)
_LINEAR = {"pressure": "pressure_solver", "viscous": "viscous_solver", "coupled": "coupled_solver"}


def _record_arrays(record: RunRecord) -> dict[str, np.ndarray]:
    out = {"record.particle_phase": np.asarray(record.particle_phase),
           "record.particle_body": np.asarray(record.particle_body)}
    for name in _RECORD_SERIES:
        values = getattr(record, name)
        out[f"record.{name}"] = np.asarray(values) if len(values) else np.zeros(0)
        out[f"record.{name}.__len__"] = np.asarray(len(values))
    return out


def _record_from(arrays: dict, meta: dict) -> RunRecord:
    record = RunRecord(body_names=list(meta["body_names"]), particle_phase=arrays["record.particle_phase"],
                       particle_body=arrays["record.particle_body"], attrs=dict(meta["attrs"]))
    for name in _RECORD_SERIES:
        if f"record.{name}.__len__" not in arrays:  # a series recorded since the checkpoint was written
            continue  # (mean_divergence): left empty, so the run file goes without it
        n = int(arrays[f"record.{name}.__len__"])
        a = arrays[f"record.{name}"]
        if n == 0:
            values = []
        elif a.ndim == 1:
            values = [v.item() for v in a]  # python scalars, as the loop appends them
        else:
            values = [row.copy() for row in a]
        setattr(record, name, values)
    record.status = meta["status"]
    record.steps = int(meta["steps"])
    record.compile_time_s = float(meta["compile_time_s"])
    record.phase_times_s = dict(meta["phase_times_s"])
    return record


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(type(value).__name__)


def save_checkpoint(solver, t: float, step: int, record: RunRecord, path: str | os.PathLike, *,
                    loop: LoopState | None = None, config_yaml: str = "", config_hash: str = "") -> Path:
    """Write the complete state of ``solver`` at time ``t`` after ``step`` steps, with the record so far.

    ``loop`` carries the run loop's own state (next sample and frame times, ...); without it the next
    sample and frame are taken from the config's intervals after ``t``. Atomic: a temporary file in the
    target directory, renamed when complete.
    """
    path = Path(path)
    if loop is None:
        tc = solver.config.time
        nxt = (np.floor(t / tc.interval + 1e-9) + 1) * tc.interval
        nfr = (np.floor(t / tc.frame_interval + 1e-9) + 1) * tc.frame_interval if tc.frame_interval else np.inf
        loop = LoopState(t=t, step=step, next_sample=float(nxt), next_frame=float(nfr), dt=0.0,
                         wall_time_s=record.wall_time_s)
    arrays = dict(solver.restart_state())
    arrays.update(_record_arrays(record))
    loop_meta = dataclasses.asdict(loop)
    meta = {
        "format": FORMAT,
        "isph_version": __version__,
        "config_yaml": config_yaml,
        "config_hash": config_hash,
        "loop": loop_meta,
        "scalars": {
            "solver": {k: v for k, v in vars(solver).items()
                       if k in ("pressure_iterations", "pressure_residual", "viscous_iterations", "singular_count")},
            "nl": {"builds": solver.nl.builds},
        },
        "record": {"body_names": list(record.body_names), "attrs": record.attrs, "status": record.status,
                   "steps": record.steps, "compile_time_s": record.compile_time_s,
                   "phase_times_s": record.phase_times_s},
    }
    meta["linear"] = {}
    for name, attr in _LINEAR.items():
        if getattr(solver, attr) is None:
            continue
        scalars, state = getattr(solver, attr).checkpoint_state()
        meta["linear"][name] = scalars
        for key, value in state.items():
            arrays[f"linear.{name}.{key}"] = value
    arrays["__meta__"] = np.frombuffer(json.dumps(meta, default=_json_default).encode("utf-8"), dtype=np.uint8)

    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, **arrays)
    return path


def load_checkpoint(path: str | os.PathLike) -> Checkpoint:
    """Read a checkpoint written by ``save_checkpoint``; ``CheckpointError`` naming the file otherwise."""
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"{path}: no such checkpoint")
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except ValueError as exc:
        if "allow_pickle" in str(exc):
            raise CheckpointError(f"{path}: holds a pickled Python object; isph checkpoints hold numeric arrays "
                                  f"only, and isph does not unpickle a file (that could run code from it)") from None
        raise CheckpointError(f"{path}: not a readable checkpoint (corrupt or truncated?): {exc}") from None
    except (OSError, zipfile.BadZipFile, EOFError) as exc:
        raise CheckpointError(f"{path}: not a readable checkpoint (corrupt or truncated?): {exc}") from None
    if "__solvers__" in arrays:
        raise CheckpointError(f"{path}: a checkpoint of an earlier isph (format 1) with its solver state pickled; "
                              f"this version does not unpickle it: start the run afresh")
    if "__meta__" not in arrays:
        raise CheckpointError(f"{path}: not an isph checkpoint (no metadata)")
    if any(a.dtype.kind not in "biuf" for a in arrays.values()):
        raise CheckpointError(f"{path}: holds arrays that are not numbers; isph checkpoints hold numeric arrays only")
    try:
        meta = json.loads(arrays.pop("__meta__").tobytes().decode("utf-8"))
    except Exception as exc:  # a damaged header
        raise CheckpointError(f"{path}: damaged checkpoint metadata: {exc}") from None
    if meta.get("format") not in READS:
        raise CheckpointError(f"{path}: checkpoint format {meta.get('format')!r}, this version reads "
                              f"{', '.join(map(str, READS))}")
    solvers = {}
    for name, scalars in meta.get("linear", {}).items():
        prefix = f"linear.{name}."
        solvers[name] = (scalars, {k[len(prefix):]: arrays.pop(k) for k in list(arrays) if k.startswith(prefix)})
    loop = LoopState(**meta["loop"])
    record = _record_from(arrays, meta["record"])
    return Checkpoint(config_yaml=meta["config_yaml"], config_hash=meta["config_hash"], loop=loop, record=record,
                      arrays={k: v for k, v in arrays.items() if not k.startswith("record.")},
                      solver_state=solvers, scalars=meta["scalars"])


def restore_solver(solver, checkpoint: Checkpoint) -> None:
    """Put the state of ``checkpoint`` into a freshly built ``StepSolver`` of the same config.

    Arrays are copied in place where shape and type agree (so that arrays shared between objects stay
    shared) and replaced otherwise (capacities that grew during the run).
    """
    owners = {"solver": solver, **{name: getattr(solver, name) for name in solver.STATE_OWNERS}}
    for key, value in checkpoint.arrays.items():
        owner_name, _, attr = key.partition(".")
        owner = owners.get(owner_name)
        if owner is None:
            continue
        current = getattr(owner, attr, None)
        if isinstance(current, np.ndarray) and current.shape == value.shape and current.dtype == value.dtype:
            current[...] = value
        else:
            setattr(owner, attr, np.array(value))
    for key, value in checkpoint.scalars.get("solver", {}).items():
        setattr(solver, key, value)
    solver.nl.builds = int(checkpoint.scalars.get("nl", {}).get("builds", solver.nl.builds))
    for name, attr in _LINEAR.items():
        state = checkpoint.solver_state.get(name)
        if state is None or getattr(solver, attr) is None:
            continue  # (a checkpoint of an earlier version holds the state of every solver, used or not)
        getattr(solver, attr).restore_checkpoint_state(*state)
    for phase, seconds in checkpoint.loop.timer_totals.items():
        solver.timer.totals[phase] = seconds


__all__ = ["save_checkpoint", "load_checkpoint", "restore_solver", "checkpoint_path_for", "run_path_for",
           "check_continuation", "changed_keys", "off_schedule", "CONTINUATION_KEYS", "Checkpoint", "CheckpointError",
           "LoopState"]
