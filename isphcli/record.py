"""What a simulation hands to the output layer: sampled body series, solver diagnostics, particle frames.

The simulation appends its samples (and the frame times) to a ``RunRecord`` as it goes, and hands each
particle frame to a ``FrameSink``. The default sink, ``KeepFrames``, keeps the frames in the record's lists,
which the run-file writer (``isphcli.output.runfile``) turns into the NetCDF layout of docs/outputs.md at the
end; ``isphcli.output.stream.RunFileStream`` appends them to the run file on disk as they come instead, so
that memory stays at about one frame. Keeping the record and the sink protocol free of I/O lets a failed or
interrupted run still be written with everything it had.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .output.series import particle_fields


@dataclass
class ProgressInfo:
    """One progress report, passed to the caller's callback (CLI progress bar, sweep monitor)."""

    time: float
    end_time: float
    step: int
    dt: float
    particles: int
    elapsed_s: float
    particle_steps_per_s: float
    pressure_iterations: int

    @property
    def fraction(self) -> float:
        return min(1.0, self.time / self.end_time) if self.end_time > 0 else 1.0

    @property
    def eta_s(self) -> float:
        """Remaining wall time from total elapsed time against progress (not the last step's rate)."""
        f = self.fraction
        return float("inf") if f <= 0 else self.elapsed_s * (1.0 - f) / f


@dataclass
class RunRecord:
    body_names: list[str]
    particle_phase: np.ndarray  # (particle,) int8: 0 fluid, 1 solid, 2 wall
    particle_body: np.ndarray  # (particle,) int32: body index, -1 for fluid and wall
    attrs: dict = field(default_factory=dict)  # case, config (YAML), dimensionless groups, ...

    time: list[float] = field(default_factory=list)
    body_x: list[np.ndarray] = field(default_factory=list)  # each (body,)
    body_y: list[np.ndarray] = field(default_factory=list)
    body_u: list[np.ndarray] = field(default_factory=list)
    body_v: list[np.ndarray] = field(default_factory=list)
    body_omega: list[np.ndarray] = field(default_factory=list)
    body_theta: list[np.ndarray] = field(default_factory=list)
    body_fx: list[np.ndarray] = field(default_factory=list)  # hydrodynamic + body force on each body
    body_fy: list[np.ndarray] = field(default_factory=list)
    body_torque: list[np.ndarray] = field(default_factory=list)  # about the body's centre, counter-clockwise
    body_contact_fx: list[np.ndarray] = field(default_factory=list)  # near-contact force, apart from body_fx/fy
    body_contact_fy: list[np.ndarray] = field(default_factory=list)
    body_contact_torque: list[np.ndarray] = field(default_factory=list)
    body_contact_fz: list[np.ndarray] = field(default_factory=list)  # 3-D
    body_gap: list[np.ndarray] = field(default_factory=list)  # smallest gap to another body since the last sample
    body_wall_gap: list[np.ndarray] = field(default_factory=list)  # smallest gap to a wall since the last sample
    # 3-D only (a case with domain.depth): z, the third components of the vectors, and the gap to the bottom
    body_z: list[np.ndarray] = field(default_factory=list)
    body_w: list[np.ndarray] = field(default_factory=list)
    body_omega_x: list[np.ndarray] = field(default_factory=list)
    body_omega_y: list[np.ndarray] = field(default_factory=list)
    body_omega_z: list[np.ndarray] = field(default_factory=list)
    body_fz: list[np.ndarray] = field(default_factory=list)
    body_torque_x: list[np.ndarray] = field(default_factory=list)
    body_torque_y: list[np.ndarray] = field(default_factory=list)
    body_torque_z: list[np.ndarray] = field(default_factory=list)
    body_bottom_gap: list[np.ndarray] = field(default_factory=list)  # sphere surface to the bottom wall z = 0
    dt: list[float] = field(default_factory=list)
    pressure_iterations: list[int] = field(default_factory=list)
    pressure_residual: list[float] = field(default_factory=list)
    viscous_iterations: list[int] = field(default_factory=list)
    kinetic_energy: list[float] = field(default_factory=list)  # Σ m |u|²/2, fluid and bodies (not walls)
    max_divergence: list[float] = field(default_factory=list)  # largest |∇·u| over the fluid particles
    mean_divergence: list[float] = field(default_factory=list)  # mean |∇·u| over the fluid particles
    contact_steps: list[int] = field(default_factory=list)

    frame_time: list[float] = field(default_factory=list)  # every frame taken, streamed or kept
    # the frames kept in memory (KeepFrames); empty when a sink streams them to disk
    particle_x: list[np.ndarray] = field(default_factory=list)  # each (particle,)
    particle_y: list[np.ndarray] = field(default_factory=list)
    particle_u: list[np.ndarray] = field(default_factory=list)
    particle_v: list[np.ndarray] = field(default_factory=list)
    particle_p: list[np.ndarray] = field(default_factory=list)
    particle_z: list[np.ndarray] = field(default_factory=list)  # 3-D only
    particle_w: list[np.ndarray] = field(default_factory=list)

    status: str = "running"  # completed | failed: REASON | interrupted
    steps: int = 0
    wall_time_s: float = 0.0
    compile_time_s: float = 0.0
    phase_times_s: dict = field(default_factory=dict)

    @property
    def particles(self) -> int:
        return int(self.particle_phase.shape[0])

    @property
    def dimension(self) -> int:
        """2, or 3 for a run of a 3-D config (the run loop sets ``attrs["dimension"]``)."""
        return int(self.attrs.get("dimension", 2))

    @property
    def frame_fields(self) -> tuple[str, ...]:
        """The names of the particle fields a frame holds, in the order a sink's ``frame`` receives them:
        ``particle_x, _y, _u, _v, _p`` in 2-D, ``particle_x, _y, _z, _u, _v, _w, _p`` in 3-D."""
        return tuple(particle_fields(self.dimension))

    def kept_frames(self) -> tuple[list, ...]:
        """The record's lists of kept frames, one per ``frame_fields`` entry."""
        return tuple(getattr(self, name) for name in self.frame_fields)

    @property
    def frames_streamed(self) -> int:
        """Frames taken whose particle fields are not in the record but in a sink's file (the first ones)."""
        return len(self.frame_time) - len(self.particle_x)


class FrameSinkError(OSError):
    """A sink could not write (disk full, file removed); the run stops with what it has.

    ``filename``: the file; ``strerror``: the cause in words (no space left, quota, I/O error)."""

    def __str__(self) -> str:
        if self.filename is not None and self.strerror:
            return f"{self.filename}: {self.strerror}"
        return super().__str__()


# The status prefix of a run stopped because a write failed (the disk, not the physics): unlike other
# failures it is continued from its checkpoint once the cause is fixed, so the checkpoint is kept.
WRITE_FAILED = "failed: could not write"


def resumable(status: str) -> bool:
    """Whether a run that ended with ``status`` keeps its checkpoint to be continued (stopped, or a write failed)."""
    return status == "interrupted" or status.startswith(WRITE_FAILED)


class FrameSink:
    """Where the run loop hands its particle frames, and tells about new samples and checkpoints.

    ``start`` is called when the run starts, before its first sample (``resumed``: with the checkpoint's record);
    ``frame`` after the frame's time was appended to ``record.frame_time``, with the particle fields in the
    order of ``record.frame_fields`` (x, y, u, v, p in 2-D; x, y, z, u, v, w, p in 3-D; the arrays are the
    solver's own: a sink that keeps them copies them); ``sample`` after each sample; ``sync`` before a checkpoint is
    written, so that the checkpoint never counts a frame the sink does not hold.
    """

    def start(self, record: RunRecord, resumed: bool = False) -> None:
        pass

    def frame(self, record: RunRecord, *fields: np.ndarray) -> None:
        raise NotImplementedError

    def sample(self, record: RunRecord) -> None:
        pass

    def sync(self, record: RunRecord) -> None:
        pass


class KeepFrames(FrameSink):
    """The frames in the record's lists, in memory (for callers that want them as arrays: tests, studies)."""

    def start(self, record: RunRecord, resumed: bool = False) -> None:
        if record.frames_streamed:
            raise ValueError(f"the first {record.frames_streamed} frames of this run were streamed to a run file, "
                             f"not kept in the checkpoint: resume it with the run file's stream "
                             f"(isphcli.output.stream.RunFileStream)")

    def frame(self, record, *fields) -> None:
        for kept, values in zip(record.kept_frames(), fields, strict=True):
            kept.append(np.array(values))
