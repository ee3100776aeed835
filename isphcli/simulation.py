"""The run loop: time-step control, sampling, progress, failure detection.

``run_simulation`` never raises for a physics failure: it returns the record with ``status`` set to
``completed``, ``failed: REASON`` or ``interrupted`` and everything sampled until then. Particle frames go to
a ``FrameSink`` (``record.py``): kept in the record by default, streamed to the run file by the command line
and the sweeps.

A 3-D config (``domain.depth`` set) runs ``step.space3d.StepSolver3`` over ``cases.space3d.setup_from_config``
in the same loop: the same time-step control, sampling, progress, checkpoints and failure handling; its samples
add z, the vectors' third components and the gap to the bottom (``_sample3``), and its particle frames z and the
z-velocity w (``_frame``, ``RunRecord.frame_fields``).
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Callable

import numpy as np

from .cases.builders import Setup, build
from .cases.space3d import Setup3, setup_from_config
from .config.models import CaseConfig, GravityForm
from .record import WRITE_FAILED, FrameSink, FrameSinkError, KeepFrames, ProgressInfo, RunRecord
from .step import SimulationUnstable, StepSolver
from .step.space3d import StepSolver3

TIME_EPS = 1e-9


def build_setup(config: CaseConfig) -> Setup | Setup3:
    """The initial particles, walls and bodies of ``config`` (built once; pass it on to ``run_simulation``): a
    ``Setup`` in 2-D, a ``Setup3`` in 3-D."""
    return setup_from_config(config) if config.dimension == 3 else build(config)


def make_solver(config: CaseConfig, setup: Setup | Setup3):
    """The step solver of ``config``'s dimension over ``setup``."""
    if config.dimension == 2:
        return StepSolver(config, setup)
    ph = config.physics
    solver = StepSolver3(setup, ph.reynolds, ph.density_ratio, gravity=ph.gravity,
                         reduced_gravity=ph.gravity_form is GravityForm.reduced, numerics=config.numerics,
                         contact=config.contact)
    solver.bodies.names[:] = [b.name for b in config.bodies]
    return solver


def describe_setup(config: CaseConfig, setup: Setup | Setup3 | None = None) -> dict:
    """What a run will be: particle counts by phase, spacing, groups and solver settings."""
    setup = setup if setup is not None else build_setup(config)
    n = config.numerics
    settings = {
        "groups": config.dimensionless_groups(),
        "scheme": n.scheme.value,
        "viscous": n.viscous.value,
        "pressure_solver": n.pressure_solver.value,
        "pressure_tolerance": n.pressure_tolerance,
        "cfl": n.cfl,
        "end_time": config.time.end,
    }
    if isinstance(setup, Setup3):
        return {
            "case": config.case or "",
            "dimension": 3,
            "particles": setup.n,
            "by_phase": setup.counts_by_phase(),
            "bodies": {b.name: int(setup.body_start[k + 1] - setup.body_start[k])
                       for k, b in enumerate(config.bodies)},
            "fluid_box": [round(v, 6) for v in setup.fluid_box],
            "dx": setup.dx,
            "h": setup.h,
            "wall_layers": setup.layers,
            **settings,
        }
    return {
        "case": config.case or "",
        "particles": setup.particles.count,
        "by_phase": setup.particles.counts_by_phase(),
        "bodies": {name: int(setup.bodies.start[k + 1] - setup.bodies.start[k])
                   for k, name in enumerate(setup.bodies.names)},
        "dx": n.dx,
        "h": n.h,
        "wall_layers": n.layers,
        **settings,
    }


# the record's series of each snapshot field, where their names differ
_RECORD_SERIES_OF = {"contact_fx": "body_contact_fx", "contact_fy": "body_contact_fy",
                     "contact_torque": "body_contact_torque"}


def _sample(record: RunRecord, solver: StepSolver | StepSolver3, t: float, dt: float, sink: FrameSink) -> None:
    if isinstance(solver, StepSolver3):
        _sample3(record, solver, t, dt)
        sink.sample(record)
        return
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
    record.dt.append(dt)
    for field in dataclasses.fields(snap):
        getattr(record, _RECORD_SERIES_OF.get(field.name, field.name)).append(getattr(snap, field.name))
    sink.sample(record)


def _sample3(record: RunRecord, solver: StepSolver3, t: float, dt: float) -> None:
    """A 3-D sample: the 2-D series with the same meaning (x, y, u, v; ω and the torque about z; θ NaN, a 3-D
    orientation has no single angle) and the 3-D ones (z, w, the vectors' components, the gap to the bottom), with
    the near-contact force and the smallest wall gap since the previous sample."""
    B, R = solver.bodies, solver.rigid
    record.time.append(t)
    for names, values in ((("body_x", "body_y", "body_z"), B.ref), (("body_u", "body_v", "body_w"), B.velocity),
                          (("body_omega_x", "body_omega_y", "body_omega_z"), B.omega),
                          (("body_fx", "body_fy", "body_fz"), R.body_force),
                          (("body_torque_x", "body_torque_y", "body_torque_z"), R.body_torque)):
        for axis, name in enumerate(names):
            getattr(record, name).append(values[:, axis].copy())
    record.body_omega.append(B.omega[:, 2].copy())
    record.body_torque.append(R.body_torque[:, 2].copy())
    record.body_theta.append(np.full(B.count, np.nan))
    record.body_bottom_gap.append(B.ref[:, 2] - B.radius)
    C = solver.contact
    for axis, name in enumerate(("body_contact_fx", "body_contact_fy", "body_contact_fz")):
        getattr(record, name).append(C.contact_force[:, axis].copy())
    wall_gap = C.window_minima()
    record.body_wall_gap.append(np.where(np.isfinite(wall_gap), wall_gap, np.nan))
    C.start_window()
    record.contact_steps.append(int(C.contact_steps[0]))
    record.dt.append(dt)
    record.pressure_iterations.append(int(solver.projection.iterations))
    record.pressure_residual.append(float(solver.projection.residual))
    record.viscous_iterations.append(int(solver.viscous.iterations))
    record.kinetic_energy.append(solver.kinetic_energy())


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


def _frame(record: RunRecord, solver: StepSolver | StepSolver3, t: float, sink: FrameSink) -> None:
    """A particle frame at ``t``: the fields of ``record.frame_fields`` (z and w too in 3-D)."""
    P = solver.particles
    record.frame_time.append(t)
    if isinstance(solver, StepSolver3):
        sink.frame(record, P.x, P.y, P.z, P.u, P.v, P.w, solver.reported_pressure())
    else:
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
    setup: Setup | Setup3 | None = None,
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
    loop = _RunLoop(config, setup if setup is not None else build_setup(config),
                    sink=_Guarded(sink if sink is not None else KeepFrames()), progress=progress,
                    progress_interval_s=progress_interval_s, should_stop=should_stop, checkpoint_path=checkpoint_path,
                    checkpoint_every_s=checkpoint_every_s, final_checkpoint=final_checkpoint)
    if resume_from is not None:
        loop.resume(resume_from)
    else:
        loop.start()
    loop.run()
    return loop.finish()


class _RunLoop:
    """The state of a run between steps (time, step count, the next sample and frame times, the timings and the
    final checkpoint's bookkeeping) and the steps of ``run_simulation``: start or resume, step to the end,
    finish the record."""

    def __init__(self, config: CaseConfig, setup: Setup | Setup3, *, sink, progress, progress_interval_s, should_stop,
                 checkpoint_path, checkpoint_every_s, final_checkpoint):
        self.config = config
        self.setup = setup
        self.solver = make_solver(config, setup)
        self.sink = sink
        self.progress = progress
        self.progress_interval_s = progress_interval_s
        self.should_stop = should_stop
        self.checkpoint_path = checkpoint_path
        self.checkpoint_every_s = checkpoint_every_s
        self.keep_final = final_checkpoint and checkpoint_path is not None
        self.final_at = None  # the time of the state in the final checkpoint, once written
        self.first_projection = self.first_dt_cfl = None
        self.checkpoint_error = None

    def start(self) -> None:
        """A run from t = 0: the record, the first sample and frame."""
        solver, P, tcfg = self.solver, self.solver.particles, self.config.time
        record = RunRecord(body_names=list(solver.bodies.names), particle_phase=P.phase.copy(),
                           particle_body=P.body.copy())
        record.attrs.update(self.config.dimensionless_groups())
        if solver.bodies.count:
            record.attrs["body_volume_ratio"] = [float(r) for r in solver.fields.body_volume_ratio]
        if isinstance(self.setup, Setup3):
            # the box the lattice built, each side rounded to whole sites (cases/space3d.py)
            record.attrs.update(dimension=3, fluid_box=[float(v) for v in self.setup.fluid_box])
        self.record = record
        self.t, self.step, self.dt = 0.0, 0, 0.0
        self.sink.start(record)
        _sample(record, solver, self.t, solver.time_step(), self.sink)  # a write error here stops the loop at once
        if self.config.output.particle_frames:
            _frame(record, solver, self.t, self.sink)
        self.next_sample = tcfg.interval
        self.next_frame = tcfg.frame_interval if tcfg.frame_interval else math.inf
        self.first_step_s = self.second_step_s = None
        self.wall_before = 0.0
        self.off_schedule = False

    def resume(self, resume_from) -> None:
        """A run from a checkpoint (a path, or one already loaded and checked against the config)."""
        from .output import checkpoint as ckpt

        if isinstance(resume_from, ckpt.Checkpoint):
            state = resume_from
        else:
            state = ckpt.load_checkpoint(resume_from)
            ckpt.check_matches(state, self.config, resume_from)
        ckpt.restore_solver(self.solver, state)
        record = self.record = state.record
        record.status = "running"
        record.attrs["restarts"] = int(record.attrs.get("restarts", 0)) + 1
        loop = state.loop
        self.off_schedule = ckpt.off_schedule(state)
        self.sink.start(record, resumed=True)
        self.t, self.step, self.next_sample, self.next_frame, self.dt = (loop.t, loop.step, loop.next_sample,
                                                                         loop.next_frame, loop.dt)
        self.first_step_s, self.second_step_s, self.wall_before = (loop.first_step_s, loop.second_step_s,
                                                                   loop.wall_time_s)
        self.first_projection, self.first_dt_cfl = loop.first_projection, loop.first_dt_cfl
        if self.first_dt_cfl is not None:  # as the first step projected it, to this config's end (a continued run's)
            self.first_projection = (self.config.time.end - 0.0) / self.first_dt_cfl

    # -- checkpoints ------------------------------------------------------------------------------
    def checkpoint_now(self) -> None:
        from .output import checkpoint as ckpt

        if self.checkpoint_path is None:
            return
        loop = ckpt.LoopState(t=self.t, step=self.step, next_sample=self.next_sample, next_frame=self.next_frame,
                              dt=self.dt, wall_time_s=self.wall_before + time.perf_counter() - self.wall0,
                              first_step_s=self.first_step_s, second_step_s=self.second_step_s,
                              timer_totals=dict(self.solver.timer.totals), first_projection=self.first_projection,
                              first_dt_cfl=self.first_dt_cfl, off_schedule=self.off_schedule)
        self.record.steps = self.step
        self.sink.sync(self.record)  # the checkpoint counts the frames streamed so far: they must be on disk
        try:
            ckpt.save_checkpoint(self.solver, self.t, self.step, self.record, self.checkpoint_path, loop=loop,
                                 config_yaml=ckpt.resolved_text(self.config), config_hash=ckpt.state_hash(self.config))
        except OSError as exc:
            raise _CheckpointUnwritable(self.checkpoint_path, exc) from exc

    def write_final(self):
        """The final checkpoint now; its time, or None (and a note) when it cannot be written: the run goes on."""
        try:
            self.checkpoint_now()
        except _CheckpointUnwritable as exc:
            self.record.attrs["final_checkpoint_error"] = str(exc)
            return None
        return self.t

    def write_failed(self, what: str, exc: BaseException) -> str:
        return f"{WRITE_FAILED} {what}: {exc} (t = {self.t:.6g}, step {self.step})"

    # -- stepping ---------------------------------------------------------------------------------
    def run(self) -> None:
        """Step to the end (or until stopped), ending with the record's status set."""
        record, end = self.record, self.config.time.end
        self.wall0 = self.last_report = self.last_checkpoint = time.perf_counter()
        try:
            while self.t < end - TIME_EPS and self._may_go_on():
                self._advance()
                self._after_step()
            if self.sink.error is not None:
                record.status = self.write_failed("the run file", self.sink.error)
                try:  # the sink is not synced (it writes nothing more): the checkpoint counts the frames on disk
                    self.checkpoint_now()
                except _CheckpointUnwritable as exc:
                    self.checkpoint_error = exc
            elif record.status == "running":
                record.status = "completed"
                if self.keep_final and self.final_at is None and not self.off_schedule:
                    self.final_at = self.write_final()  # before a last sample or frame off the sampling grid
        except SimulationUnstable as exc:
            record.status = f"failed: {exc} (t = {self.t:.6g}, step {self.step})"
        except _CheckpointUnwritable as exc:  # an earlier checkpoint, if any, is whole
            record.status = self.write_failed("the checkpoint", exc)
        except KeyboardInterrupt:
            record.status = "interrupted"

    def _may_go_on(self) -> bool:
        """Whether to take another step: not after a write error, a stop request or ``time.max_steps``. Writes the
        final checkpoint where the steps start to aim at the end between two samples."""
        tcfg = self.config.time
        if self.sink.error is not None:
            return False
        if self.should_stop is not None and self.should_stop():
            self.record.status = "interrupted"
            if self.final_at is None:  # else the final checkpoint, at the start of this interval, resumes it
                self.checkpoint_now()
            return False
        if tcfg.max_steps is not None and self.step >= tcfg.max_steps:
            return False
        if not self.off_schedule and tcfg.end < min(self.next_sample, self.next_frame):
            # from here the steps aim at the end time between two samples, where a run to a later end
            # takes other steps: the state a longer run passes through is this one
            if self.keep_final:
                self.final_at = self.write_final()
            self.off_schedule = True
        return True

    def _advance(self) -> None:
        """One step, landing on sample and frame times exactly with equal steps no larger than the CFL step."""
        solver, tcfg, end = self.solver, self.config.time, self.config.time.end
        dt_cfl = solver.time_step()
        if not (dt_cfl > 0.0 and math.isfinite(dt_cfl)):
            raise SimulationUnstable(f"time step is {dt_cfl}")
        target = min(self.next_sample, self.next_frame, end)
        gap = target - self.t
        self.dt = dt = gap / max(1, math.ceil(gap / dt_cfl - 1e-9))
        if tcfg.max_step_factor is not None:
            projected = self.step + (end - self.t) / dt_cfl
            if self.first_projection is None:
                self.first_projection, self.first_dt_cfl = projected, dt_cfl
            elif projected > tcfg.max_step_factor * self.first_projection:
                raise SimulationUnstable(
                    f"the time step collapsed to {dt_cfl:.3g}: {projected:.3g} steps projected, more than "
                    f"time.max_step_factor = {tcfg.max_step_factor:g} times the {self.first_projection:.3g} "
                    f"projected at the first step")
        started = time.perf_counter()
        solver.advance(dt)
        elapsed_step = time.perf_counter() - started
        if self.first_step_s is None:
            self.first_step_s = elapsed_step
        elif self.second_step_s is None:
            self.second_step_s = elapsed_step
        self.step += 1
        self.record.steps = self.step  # so that a sink writing as it goes can say how far the run got
        t = self.t
        self.t = target if abs(t + dt - target) < TIME_EPS * max(1.0, target) else t + dt

    def _after_step(self) -> None:
        """The samples, frames, progress reports and periodic checkpoints due at the new time."""
        tcfg, record, solver = self.config.time, self.record, self.solver
        if self.t >= self.next_sample - TIME_EPS:
            _sample(record, solver, self.t, self.dt, self.sink)
            self.next_sample += tcfg.interval
        if self.t >= self.next_frame - TIME_EPS:
            if self.config.output.particle_frames:
                _frame(record, solver, self.t, self.sink)
            self.next_frame += tcfg.frame_interval
        now = time.perf_counter()
        if self.progress is not None and now - self.last_report >= self.progress_interval_s:
            self.last_report = now
            self._report(self.wall_before + now - self.wall0)
        if self.checkpoint_every_s is not None and now - self.last_checkpoint >= self.checkpoint_every_s \
                and self.sink.error is None and self.final_at is None:
            self.checkpoint_now()
            self.last_checkpoint = time.perf_counter()

    def _report(self, elapsed: float) -> None:
        count = self.solver.particles.count
        self.progress(ProgressInfo(self.t, self.config.time.end, self.step, self.dt, count, elapsed,
                                   count * self.step / max(elapsed, 1e-12), int(self.solver.projection.iterations)))

    # -- the end ----------------------------------------------------------------------------------
    def finish(self) -> RunRecord:
        """The record completed: a last sample and frame at the time reached, the timings and the attributes."""
        record, solver, t = self.record, self.solver, self.t
        if self.checkpoint_error is not None:
            record.status += f"; no checkpoint written: {self.checkpoint_error}"
        record.steps = self.step
        record.wall_time_s = self.wall_before + time.perf_counter() - self.wall0
        if self.first_step_s is not None and self.second_step_s is not None:
            record.compile_time_s = max(0.0, self.first_step_s - self.second_step_s)
        failed = record.status.startswith("failed")
        if (not record.time or record.time[-1] < t - TIME_EPS) and not failed:
            _sample(record, solver, t, self.dt, self.sink)
        if self.config.output.particle_frames and (not record.frame_time or record.frame_time[-1] < t - TIME_EPS) \
                and not failed:
            _frame(record, solver, t, self.sink)
        if self.sink.error is not None and not record.status.startswith("failed"):
            # the record holds the whole run; a stopped run's checkpoint was written before this last sample
            record.status = self.write_failed("the run file", self.sink.error)
        record.phase_times_s = dict(solver.timer.totals)
        if self.final_at is not None and record.status == "completed":
            record.attrs["final_checkpoint_time"] = self.final_at
        record.attrs.update({
            "neighbour_builds": solver.nl.builds,
            "pressure_preconditioner_setups": solver.projection.solver.setups,
            "pressure_full_matrix_fallbacks": getattr(solver.projection.solver, "full_matrix_fallbacks", 0),
            "final_time": t,
            **_thread_attributes(),
        })
        if self.progress is not None:
            self._report(record.wall_time_s)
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


__all__ = ["run_simulation", "build_setup", "make_solver", "describe_setup", "particle_steps_per_second"]
