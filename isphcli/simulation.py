"""The run loop: time-step control, sampling, progress, failure detection.

``run_simulation`` never raises for a physics failure: it returns the record with ``status`` set to
``completed``, ``failed: REASON`` or ``interrupted`` and everything sampled until then. Particle frames go to
a ``FrameSink`` (``record.py``): kept in the record by default, streamed to the run file by the command line
and the sweeps.
"""

from __future__ import annotations

import math
import time
from typing import Callable


from .cases.builders import Setup, build
from .config.models import CaseConfig
from .record import WRITE_FAILED, FrameSink, FrameSinkError, KeepFrames, ProgressInfo, RunRecord
from .step import SimulationUnstable, StepSolver

TIME_EPS = 1e-9


def build_setup(config: CaseConfig) -> Setup:
    """The initial particles, walls and bodies of ``config`` (built once; pass it on to ``run_simulation``)."""
    return build(config)


def describe_setup(config: CaseConfig, setup: Setup | None = None) -> dict:
    """What a run will be: particle counts by phase, spacing, groups and solver settings."""
    setup = setup if setup is not None else build(config)
    n = config.numerics
    return {
        "case": config.case or "",
        "particles": setup.particles.count,
        "by_phase": setup.particles.counts_by_phase(),
        "bodies": {name: int(setup.bodies.start[k + 1] - setup.bodies.start[k])
                   for k, name in enumerate(setup.bodies.names)},
        "dx": n.dx,
        "h": n.h,
        "wall_layers": n.layers,
        "groups": config.dimensionless_groups(),
        "scheme": n.scheme.value,
        "viscous": n.viscous.value,
        "pressure_solver": n.pressure_solver.value,
        "pressure_tolerance": n.pressure_tolerance,
        "cfl": n.cfl,
        "end_time": config.time.end,
    }


def _sample(record: RunRecord, solver: StepSolver, t: float, dt: float, sink: FrameSink) -> None:
    B = solver.bodies
    snap = solver.snapshot()
    solver.contact.start_window()
    record.time.append(t)
    record.body_x.append(B.ref_x.copy())
    record.body_y.append(B.ref_y.copy())
    record.body_u.append(B.u.copy())
    record.body_v.append(B.v.copy())
    record.body_omega.append(B.omega.copy())
    record.body_theta.append(B.theta.copy())
    record.body_fx.append(snap.body_fx)
    record.body_fy.append(snap.body_fy)
    record.body_torque.append(snap.body_torque)
    record.body_contact_fx.append(snap.contact_fx)
    record.body_contact_fy.append(snap.contact_fy)
    record.body_contact_torque.append(snap.contact_torque)
    record.body_gap.append(snap.body_gap)
    record.body_wall_gap.append(snap.body_wall_gap)
    record.dt.append(dt)
    record.pressure_iterations.append(snap.pressure_iterations)
    record.pressure_residual.append(snap.pressure_residual)
    record.viscous_iterations.append(snap.viscous_iterations)
    record.kinetic_energy.append(snap.kinetic_energy)
    record.max_divergence.append(snap.max_divergence)
    record.mean_divergence.append(snap.mean_divergence)
    record.contact_steps.append(snap.contact_steps)
    sink.sample(record)


class _CheckpointUnwritable(Exception):
    """The checkpoint could not be written (``cause``: why, in words); an earlier one is left whole."""

    def __init__(self, path, exc: OSError):
        super().__init__(f"{path}: {exc.strerror or exc}")


class _Guarded(FrameSink):
    """The run's sink, with its first ``FrameSinkError`` kept in ``error`` instead of raised, so that the
    step that met it completes its bookkeeping and the run can stop with a consistent checkpoint. From then
    on nothing more is written; the frame whose write failed, and any after it, go into the record (the
    checkpoint then holds them, and ``frames_streamed`` counts only frames on disk)."""

    def __init__(self, sink: FrameSink):
        self.sink = sink
        self.error: FrameSinkError | None = None

    def start(self, record, resumed=False):
        self.sink.start(record, resumed)

    def frame(self, record, *fields):
        if self.error is None:
            try:
                return self.sink.frame(record, *fields)
            except FrameSinkError as exc:
                self.error = exc
        KeepFrames().frame(record, *fields)

    def sample(self, record):
        self._call(self.sink.sample, record)

    def sync(self, record):
        self._call(self.sink.sync, record)

    def _call(self, method, record):
        if self.error is None:
            try:
                method(record)
            except FrameSinkError as exc:
                self.error = exc


def _frame(record: RunRecord, solver: StepSolver, t: float, sink: FrameSink) -> None:
    P = solver.particles
    record.frame_time.append(t)
    sink.frame(record, P.x, P.y, P.u, P.v, solver.reported_pressure())


def run_simulation(
    config: CaseConfig,
    *,
    progress: Callable[[ProgressInfo], None] | None = None,
    progress_interval_s: float = 0.5,
    should_stop: Callable[[], bool] | None = None,
    checkpoint_path=None,
    checkpoint_every_s: float | None = None,
    resume_from=None,
    setup: Setup | None = None,
    sink: FrameSink | None = None,
    final_checkpoint: bool = False,
) -> RunRecord:
    """Run ``config`` to its end time (or ``time.max_steps``, or until ``should_stop()`` says so).

    With ``checkpoint_path``, the complete state is written there every ``checkpoint_every_s`` seconds of
    wall time (if given) and when the run is asked to stop; ``resume_from`` continues from such a
    checkpoint (of the same config) instead of starting at t = 0 (``isphcli.output.checkpoint``): a path, or a
    checkpoint already loaded and checked against ``config`` (so that it is read once). ``setup``: the
    case's initial particles when the caller built them already (``build_setup``). ``sink`` receives the
    particle frames (default ``KeepFrames``: in the record's lists). A ``FrameSinkError`` from it (or an
    ``OSError`` writing a checkpoint) stops the run with status ``failed: could not write ...`` (``WRITE_FAILED``)
    after writing a checkpoint at ``checkpoint_path`` where it can, to continue once the cause is fixed; one
    from ``sink.start`` is raised: nothing was computed.

    ``final_checkpoint`` (with ``checkpoint_path``): a completed run keeps a checkpoint there from which a run
    of the same config to a later ``time.end`` continues bitwise as one run straight through. It holds the
    last state a longer run passes through too: the end itself when the run's steps landed on it as on a
    sample or frame time, else the state at the last sample or frame time before the end, written when the
    steps start to aim at the end between two samples. The record says when: ``final_checkpoint_time``.
    """
    from .output import checkpoint as ckpt

    setup = setup if setup is not None else build(config)
    solver = StepSolver(config, setup)
    P = solver.particles
    tcfg = config.time
    end = tcfg.end
    frames = config.output.particle_frames
    sink = _Guarded(sink if sink is not None else KeepFrames())
    if resume_from is not None:
        if isinstance(resume_from, ckpt.Checkpoint):
            state = resume_from
        else:
            state = ckpt.load_checkpoint(resume_from)
            ckpt.check_matches(state, config, resume_from)
        ckpt.restore_solver(solver, state)
        record = state.record
        record.status = "running"
        record.attrs["restarts"] = int(record.attrs.get("restarts", 0)) + 1
        loop = state.loop
        off_schedule = ckpt.off_schedule(state)
        sink.start(record, resumed=True)
        t, step, next_sample, next_frame, dt = loop.t, loop.step, loop.next_sample, loop.next_frame, loop.dt
        first_step_s, second_step_s, wall_before = loop.first_step_s, loop.second_step_s, loop.wall_time_s
    else:
        record = RunRecord(body_names=list(setup.bodies.names), particle_phase=P.phase.copy(),
                           particle_body=P.body.copy())
        record.attrs.update(config.dimensionless_groups())
        if setup.bodies.count:
            record.attrs["body_volume_ratio"] = [float(r) for r in solver.fields.body_volume_ratio]
        t = 0.0
        step = 0
        sink.start(record)
        _sample(record, solver, t, solver.time_step(), sink)  # a write error here stops the loop at once
        if frames:
            _frame(record, solver, t, sink)
        next_sample = tcfg.interval
        next_frame = tcfg.frame_interval if tcfg.frame_interval else math.inf
        first_step_s = second_step_s = None
        dt = 0.0
        wall_before = 0.0
        off_schedule = False
    first_projection, first_dt_cfl = (loop.first_projection, loop.first_dt_cfl) if resume_from is not None \
        else (None, None)
    if first_dt_cfl is not None:  # as the first step projected it, to this config's end (a continued run's)
        first_projection = (end - 0.0) / first_dt_cfl
    keep_final = final_checkpoint and checkpoint_path is not None
    final_at = None  # the time of the state in the final checkpoint, once written
    wall0 = time.perf_counter()
    last_report = wall0
    last_checkpoint = wall0

    def checkpoint_now():
        if checkpoint_path is None:
            return
        loop = ckpt.LoopState(t=t, step=step, next_sample=next_sample, next_frame=next_frame, dt=dt,
                              wall_time_s=wall_before + time.perf_counter() - wall0, first_step_s=first_step_s,
                              second_step_s=second_step_s, timer_totals=dict(solver.timer.totals),
                              first_projection=first_projection, first_dt_cfl=first_dt_cfl,
                              off_schedule=off_schedule)
        record.steps = step
        sink.sync(record)  # the checkpoint counts the frames streamed so far: they must be on disk
        try:
            ckpt.save_checkpoint(solver, t, step, record, checkpoint_path, loop=loop,
                                 config_yaml=ckpt.resolved_text(config), config_hash=ckpt.state_hash(config))
        except OSError as exc:
            raise _CheckpointUnwritable(checkpoint_path, exc) from exc

    def write_final():
        """The final checkpoint now; its time, or None (and a note) when it cannot be written: the run goes on."""
        try:
            checkpoint_now()
        except _CheckpointUnwritable as exc:
            record.attrs["final_checkpoint_error"] = str(exc)
            return None
        return t

    def write_failed(what: str, exc: BaseException) -> str:
        return f"{WRITE_FAILED} {what}: {exc} (t = {t:.6g}, step {step})"

    checkpoint_error = None
    try:
        while t < end - TIME_EPS:
            if sink.error is not None:
                break
            if should_stop is not None and should_stop():
                record.status = "interrupted"
                if final_at is None:  # else the final checkpoint, at the start of this interval, resumes it
                    checkpoint_now()
                break
            if tcfg.max_steps is not None and step >= tcfg.max_steps:
                break
            if not off_schedule and end < min(next_sample, next_frame):
                # from here the steps aim at the end time between two samples, where a run to a later end
                # takes other steps: the state a longer run passes through is this one
                if keep_final:
                    final_at = write_final()
                off_schedule = True
            dt_cfl = solver.time_step()
            if not (dt_cfl > 0.0 and math.isfinite(dt_cfl)):
                raise SimulationUnstable(f"time step is {dt_cfl}")
            target = min(next_sample, next_frame, end)
            gap = target - t
            # land on sample times exactly, with equal steps no larger than the CFL step
            dt = gap / max(1, math.ceil(gap / dt_cfl - 1e-9))
            if tcfg.max_step_factor is not None:
                projected = step + (end - t) / dt_cfl
                if first_projection is None:
                    first_projection, first_dt_cfl = projected, dt_cfl
                elif projected > tcfg.max_step_factor * first_projection:
                    raise SimulationUnstable(
                        f"the time step collapsed to {dt_cfl:.3g}: {projected:.3g} steps projected, more than "
                        f"time.max_step_factor = {tcfg.max_step_factor:g} times the {first_projection:.3g} "
                        f"projected at the first step")
            ts = time.perf_counter()
            solver.advance(dt)
            elapsed_step = time.perf_counter() - ts
            if first_step_s is None:
                first_step_s = elapsed_step
            elif second_step_s is None:
                second_step_s = elapsed_step
            step += 1
            record.steps = step  # so that a sink writing as it goes can say how far the run got
            t = target if abs(t + dt - target) < TIME_EPS * max(1.0, target) else t + dt
            if t >= next_sample - TIME_EPS:
                _sample(record, solver, t, dt, sink)
                next_sample += tcfg.interval
            if t >= next_frame - TIME_EPS:
                if frames:
                    _frame(record, solver, t, sink)
                next_frame += tcfg.frame_interval
            now = time.perf_counter()
            if progress is not None and now - last_report >= progress_interval_s:
                last_report = now
                elapsed = wall_before + now - wall0
                progress(ProgressInfo(t, end, step, dt, P.count, elapsed, P.count * step / max(elapsed, 1e-12),
                                      int(solver.projection.iterations)))
            if checkpoint_every_s is not None and now - last_checkpoint >= checkpoint_every_s \
                    and sink.error is None and final_at is None:
                checkpoint_now()
                last_checkpoint = time.perf_counter()
        if sink.error is not None:
            record.status = write_failed("the run file", sink.error)
            try:  # the sink is not synced (it writes nothing more): the checkpoint counts the frames on disk
                checkpoint_now()
            except _CheckpointUnwritable as exc:
                checkpoint_error = exc
        elif record.status == "running":
            record.status = "completed"
            if keep_final and final_at is None and not off_schedule:
                final_at = write_final()  # before a last sample or frame off the sampling grid
    except SimulationUnstable as exc:
        record.status = f"failed: {exc} (t = {t:.6g}, step {step})"
    except _CheckpointUnwritable as exc:  # an earlier checkpoint, if any, is whole
        record.status = write_failed("the checkpoint", exc)
    except KeyboardInterrupt:
        record.status = "interrupted"
    if checkpoint_error is not None:
        record.status += f"; no checkpoint written: {checkpoint_error}"
    record.steps = step
    record.wall_time_s = wall_before + time.perf_counter() - wall0
    if first_step_s is not None and second_step_s is not None:
        record.compile_time_s = max(0.0, first_step_s - second_step_s)
    if (not record.time or record.time[-1] < t - TIME_EPS) and not record.status.startswith("failed"):
        _sample(record, solver, t, dt, sink)
    if frames and (not record.frame_time or record.frame_time[-1] < t - TIME_EPS) \
            and not record.status.startswith("failed"):
        _frame(record, solver, t, sink)
    if sink.error is not None and not record.status.startswith("failed"):
        # the record holds the whole run; a stopped run's checkpoint was written before this last sample
        record.status = write_failed("the run file", sink.error)
    record.phase_times_s = dict(solver.timer.totals)
    if final_at is not None and record.status == "completed":
        record.attrs["final_checkpoint_time"] = final_at
    record.attrs.update({
        "neighbour_builds": solver.nl.builds,
        "pressure_preconditioner_setups": solver.projection.solver.setups,
        "pressure_full_matrix_fallbacks": getattr(solver.projection.solver, "full_matrix_fallbacks", 0),
        "final_time": t,
        **_thread_attributes(),
    })
    if progress is not None:
        elapsed = record.wall_time_s
        progress(ProgressInfo(t, end, step, dt, P.count, elapsed, P.count * step / max(elapsed, 1e-12),
                              int(solver.projection.iterations)))
    return record


def _thread_attributes() -> dict:
    """numba's thread count and threading layer for this run: they change its speed, never its result."""
    import numba

    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel region has run in this process
        layer = "none"
    return {"threads": int(numba.get_num_threads()), "threading_layer": layer}


def particle_steps_per_second(record: RunRecord) -> float:
    run_time = record.wall_time_s - record.compile_time_s
    return record.particles * record.steps / run_time if run_time > 0 else float("nan")


__all__ = ["run_simulation", "describe_setup", "particle_steps_per_second"]
