"""Run files written as the run goes: ``RunFileStream``, the frame sink of ``isph run`` and ``isph sweep``.

The run file is built at ``<run>.nc.part`` beside the target (docs/outputs.md, "Run file"): created when the
run starts (dimensions, the particles' phase and body, the attributes known then, status ``partial``), each
particle frame appended when it is taken, the body samples copied from the record, and the file flushed to
the operating system after every frame and at least every ``sync_every_s`` of wall time, and synced to the
disk before every checkpoint. At the end the final attributes are written and the file is renamed over the
target, so the target name only ever holds a whole file. Memory: the frame being written, whatever the
number of frames (the particle fields bypass HDF5's chunk cache).

A run killed outright leaves ``<run>.nc.part`` as of its last flush: a readable run file with status
``partial``. A checkpoint counts the frames already on disk instead of holding them; a resumed run builds a
new partial file from the checkpoint's record (samples, frame times) and the first frames of the file the
interrupted run left (``<run>.nc.part`` after a kill, ``<run>.nc`` after a stop), dropping frames written
after the checkpoint, then goes on appending.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from ..config.identity import same_run
from ..config.models import CaseConfig
from ..record import FrameSink, FrameSinkError, RunRecord
from .atomic import _default_mode, atomic_path
from .runfile import (BODY_ATTRS, FRAME_TIME_ATTRS, PARTICLE_BODY_ATTRS, PHASE_ATTRS, TIME_ATTRS, complete_samples,
                      kept_series, run_attributes)
from .series import SERIES, particle_fields

PART_SUFFIX = ".part"
PARTIAL = "partial"  # the status of a file still being written (or left by a killed run)
SAMPLE_CHUNK = 512  # samples per HDF5 chunk: a flush rewrites one small chunk, not one per sample
_WRITE_ERRORS = (OSError, RuntimeError)  # netCDF4 reports HDF5 failures (disk full) as RuntimeError


PROBE_BYTES = 1 << 20
_PLAIN_CAUSES = (errno.ENOSPC, errno.EDQUOT, errno.EIO, errno.EROFS)  # the system's own word: no probe needed


def _probe(directory: Path) -> str | None:
    """The file system's answer to writing a small file in ``directory``: its error in words, or None."""
    try:
        fd, name = tempfile.mkstemp(dir=directory, prefix=".isph-probe.", suffix=".tmp")
        try:
            os.write(fd, bytes(PROBE_BYTES))
            os.fsync(fd)
        finally:
            os.close(fd)
            os.unlink(name)
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def write_error(path: Path, exc: BaseException) -> FrameSinkError:
    """A ``FrameSinkError`` naming ``path`` and the cause of ``exc`` (no space left, quota, I/O error)."""
    if isinstance(exc, FrameSinkError):
        return exc
    errno_ = exc.errno if isinstance(exc, OSError) else None
    said = (exc.strerror or os.strerror(errno_)) if errno_ else str(exc)
    if errno_ in _PLAIN_CAUSES:
        return FrameSinkError(errno_, said, str(path))
    # HDF5 reports a full disk as "NetCDF: HDF error", or as EACCES when it creates a file: ask the file system
    cause = _probe(Path(path).parent)
    return FrameSinkError(errno_, f"{cause} ({said})" if cause else said, str(path))


def part_path_for(path: str | os.PathLike) -> Path:
    """``out/run.nc`` -> ``out/run.nc.part``: where the run file grows while the run goes."""
    path = Path(path)
    return path.with_name(path.name + PART_SUFFIX)


class _RunFile:
    """One open run file being written: the netCDF dataset and how many samples and frames it holds."""

    def __init__(self, path: Path, record: RunRecord, config: CaseConfig):
        import netCDF4

        self.path = path
        self.samples = 0
        self.frames = 0
        self.series: list[str] | None = None  # the sample variables, made with the first sample
        self._comp = {"zlib": True, "complevel": 4, "shuffle": True} if config.output.compression else {}
        self._nb = len(record.body_names)
        self.fields = particle_fields(config.dimension)  # the frames' variables: name -> (units, long name)
        with _no_chunk_cache():
            self.nc = netCDF4.Dataset(path, "w", format="NETCDF4")
            self._define(record)

    def _define(self, record: RunRecord) -> None:
        nc = self.nc
        nc.set_auto_mask(False)
        nc.createDimension("time", None)
        nc.createDimension("body", self._nb)
        nc.createDimension("frame", None)
        nc.createDimension("particle", record.particles)
        self._float("time", ("time",), (SAMPLE_CHUNK,), TIME_ATTRS)
        body = nc.createVariable("body", str, ("body",))
        body.setncatts(BODY_ATTRS)
        if self._nb:
            body[:] = np.array(record.body_names, dtype=object)
        self._float("frame_time", ("frame",), (SAMPLE_CHUNK,), FRAME_TIME_ATTRS)
        for name, (units, long_name) in self.fields.items():
            # one frame per chunk: a frame is written, and read by the renderer, as a whole
            self._float(name, ("frame", "particle"), (1, max(1, record.particles)),
                        {"units": units, "long_name": long_name, "coordinates": "frame_time"})
        for name, dtype, values, attrs in (("particle_phase", "i1", record.particle_phase, PHASE_ATTRS),
                                           ("particle_body", "i4", record.particle_body, PARTICLE_BODY_ATTRS)):
            var = nc.createVariable(name, dtype, ("particle",), fill_value=False,
                                    **(self._comp if record.particles else {}))
            var.setncatts(attrs)
            if record.particles:
                var[:] = np.asarray(values)

    def _float(self, name, dims, chunks, attrs):
        var = self.nc.createVariable(name, "f8", dims, fill_value=np.nan, chunksizes=chunks, **self._comp)
        var.setncatts(attrs)
        return var

    def add_samples(self, record: RunRecord, final: bool = False) -> None:
        """Write the record's samples not in the file yet (the complete ones)."""
        n = complete_samples(record)
        if self.series is None:
            if n == 0 and not final:
                return  # which extras the solver fills is known from its first sample
            self.series = kept_series(record, n)
            for name in self.series:
                spec = SERIES[name]
                per_body = spec.per_body
                dims, chunks = (("time", "body"), (SAMPLE_CHUNK, max(1, self._nb))) if per_body else \
                    (("time",), (SAMPLE_CHUNK,))
                attrs = {"units": spec.units, "long_name": spec.long_name}
                if np.dtype(spec.dtype).kind == "f":
                    self._float(name, dims, chunks, attrs)
                else:
                    var = self.nc.createVariable(name, np.dtype(spec.dtype), dims, fill_value=False,
                                                 chunksizes=chunks, **self._comp)
                    var.setncatts(attrs)
        k = self.samples
        if n <= k:
            return
        for name in self.series:
            spec, values = SERIES[name], getattr(record, name)
            rows = values[k:n]
            if len(rows) < n - k:  # an extra the solver stopped filling: the file keeps its length
                rows = list(rows) + [np.nan if np.dtype(spec.dtype).kind == "f" else 0] * (n - k - len(rows))
                rows = [np.full(self._nb, r) if spec.per_body and np.ndim(r) == 0 else r for r in rows]
            a = np.asarray(rows, dtype=spec.dtype)
            if spec.per_body:
                if self._nb:
                    self.nc[name][k:n, :] = a.reshape(n - k, self._nb)
            else:
                self.nc[name][k:n] = a
        self.nc["time"][k:n] = np.asarray(record.time[k:n], dtype=np.float64)
        self.samples = n

    def add_frame(self, t: float, fields) -> None:
        k = self.frames
        for name, values in zip(self.fields, fields, strict=True):
            self.nc[name][k, :] = values
        self.nc["frame_time"][k] = t  # last: a frame with its time is a whole frame
        self.frames = k + 1

    def copy_frames(self, source, n: int) -> None:
        """The first ``n`` frames of ``source`` (an open netCDF4 dataset), one at a time."""
        for k in range(n):
            self.add_frame(float(source["frame_time"][k]), [source[name][k, :] for name in self.fields])

    def whole(self) -> bool:
        """Whether the file's dimensions are its whole samples and frames (a write cut short grows them)."""
        return len(self.nc.dimensions["time"]) == self.samples and len(self.nc.dimensions["frame"]) == self.frames

    def set_attributes(self, attrs: dict) -> None:
        for key in self.nc.ncattrs():
            if key not in attrs:
                self.nc.delncattr(key)
        self.nc.setncatts(attrs)

    def sync(self) -> None:
        self.nc.sync()

    def close(self) -> None:
        nc, self.nc = self.nc, None
        if nc is not None and nc.isopen():
            nc.close()


@contextlib.contextmanager
def _no_chunk_cache():
    """Variables defined or opened inside get no HDF5 chunk cache. A frame is one chunk, written or read
    whole, so the cache saves nothing, and by default it keeps up to 64 MB of chunks per variable: for the
    five particle fields, the memory of some 120 frames of 65,000 particles. (netCDF4's per-variable
    ``set_var_chunk_cache`` did not lower the memory in netCDF-C 4.10; the default for new variables does.)"""
    import netCDF4

    before = netCDF4.get_chunk_cache()
    netCDF4.set_chunk_cache(0, 1, 1.0)
    try:
        yield
    finally:
        netCDF4.set_chunk_cache(*before)


def _readable(path: Path):
    """``path`` opened read-only as a netCDF4 dataset (uncached), or None."""
    import netCDF4

    try:
        with _no_chunk_cache():
            nc = netCDF4.Dataset(path, "r")
        nc.set_auto_mask(False)
    except Exception:  # missing, truncated, not NetCDF: not a source of frames
        return None
    return nc


def _fsync(path: Path) -> None:
    with open(path, "rb+") as f:
        os.fsync(f.fileno())


class RunFileStream(FrameSink):
    """The run file of ``config`` at ``path``, written as the run goes (module docstring).

    ``sources``: more run files (or their ``.part``) where a resumed run may find its first frames, besides
    ``path`` and its ``.part`` (``isph run --resume`` adds the run file beside the checkpoint).
    ``source_config``: the config those files were written with, when it is not ``config``: a continued run's
    checkpoint's, whose ``time.end`` was earlier (``checkpoint.CONTINUATION_KEYS``).
    """

    def __init__(self, path: str | os.PathLike, config: CaseConfig, *, sources=(), sync_every_s: float = 5.0,
                 source_config: CaseConfig | None = None):
        self.path = Path(path)
        self.part = part_path_for(self.path)
        self.config = config
        self.source_config = source_config if source_config is not None else config
        self.sync_every_s = sync_every_s
        self.record: RunRecord | None = None  # the record of the run, once started
        candidates = [self.part, self.path]
        for s in map(Path, sources):
            candidates += [part_path_for(s), s]
        self._sources = list(dict.fromkeys(candidates))
        self._file: _RunFile | None = None
        self._last_sync = 0.0

    # ------------------------------------------------------------------------------ resuming

    def _holds(self, nc, record: RunRecord, n: int) -> bool:
        try:
            if any(name not in nc.variables for name in ("frame_time", *particle_fields(self.config.dimension))) \
                    or len(nc.dimensions["particle"]) != record.particles:
                return False
            times = np.asarray(nc["frame_time"][:], dtype=np.float64)
            return times.size >= n and np.array_equal(times[:n], np.asarray(record.frame_time[:n], np.float64)) \
                and same_run(str(nc.getncattr("config")), str(nc.getncattr("config_hash")), self.source_config)
        except Exception:  # a damaged file: not a source
            return False

    def resume_source(self, record: RunRecord) -> Path | None:
        """The file holding the first ``record.frames_streamed`` frames of the run; ``CheckpointError`` if none."""
        from .checkpoint import CheckpointError

        n = record.frames_streamed
        if n == 0:
            return None
        for candidate in self._sources:
            nc = _readable(candidate) if candidate.is_file() else None
            if nc is None:
                continue
            try:
                if self._holds(nc, record, n):
                    return candidate
            finally:
                nc.close()
        raise CheckpointError(
            f"the checkpoint counts {n} particle frames written to the run file, and none of "
            f"{', '.join(map(str, self._sources))} holds them (removed, or of another run): start the run afresh")

    def check_resume(self, checkpoint) -> None:
        """``CheckpointError`` unless the frames ``checkpoint`` counts as written can be found (before a run)."""
        self.resume_source(checkpoint.record)

    # ------------------------------------------------------------------------------ the sink

    def start(self, record: RunRecord, resumed: bool = False) -> None:
        self.record = record
        try:
            self._file = self._build(self.part, record)
        except _WRITE_ERRORS as exc:
            raise write_error(self.part, exc) from exc

    def _build(self, target: Path, record: RunRecord, current: _RunFile | None = None) -> _RunFile:
        """A new file at ``target`` with the record's samples and its frames: those on disk (the first ones
        of ``current``, or of the resume source), then those in memory."""
        from .checkpoint import CheckpointError

        # a frame whose write failed is kept in the record (simulation.py): the file's whole frames up to it
        n = min(current.frames, record.frames_streamed) if current is not None else record.frames_streamed
        source = None
        if n:
            source = current.nc if current is not None else _readable(self.resume_source(record))
            if source is None:
                raise CheckpointError(f"the file holding the first {n} frames of the run could not be opened")
        if source is None and current is None:
            tmp = target  # nothing to read first: written in place (a killed start leaves no stray file)
        else:  # the source may be ``target`` itself: built beside it, then renamed over it
            fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
            os.close(fd)
            tmp = Path(tmp_name)
        try:
            new = _RunFile(tmp, record, self.config)
            attrs = run_attributes(record, self.config)
            attrs["status"] = PARTIAL
            new.set_attributes(attrs)
            if n:
                new.copy_frames(source, n)
            kept = record.kept_frames()
            if self.config.output.particle_frames:
                for k, fields in enumerate(zip(*kept)):  # frames of a record that kept them in memory
                    new.add_frame(float(record.frame_time[record.frames_streamed + k]), fields)
            for values in kept:
                values.clear()
            new.add_samples(record)
            new.sync()
            os.chmod(tmp, _default_mode())
            if tmp != target:
                os.replace(tmp, target)
            new.path = target
            return new
        except BaseException:
            if "new" in locals():
                new.close()
            tmp.unlink(missing_ok=True)
            raise
        finally:
            if source is not None and current is None:
                source.close()

    def frame(self, record, *fields) -> None:
        try:
            self._file.add_frame(float(record.frame_time[-1]), fields)
            self._flush(record)
        except _WRITE_ERRORS as exc:
            raise write_error(self.part, exc) from exc

    def sample(self, record) -> None:
        if time.monotonic() - self._last_sync >= self.sync_every_s:
            try:
                self._flush(record)
            except _WRITE_ERRORS as exc:
                raise write_error(self.part, exc) from exc

    def sync(self, record) -> None:
        try:
            self._flush(record)
            _fsync(self.part)  # a checkpoint follows, fsynced: it must not count frames a power cut could lose
        except _WRITE_ERRORS as exc:
            raise write_error(self.part, exc) from exc

    def _flush(self, record) -> None:
        self._file.add_samples(record)
        # how far the run got, for a reader of the partial file (the final values replace them at the end)
        self._file.nc.setncattr("steps", int(record.steps))
        self._file.nc.setncattr("final_time", float(max(record.time[-1:] + record.frame_time[-1:], default=0.0)))
        self._file.sync()
        self._last_sync = time.monotonic()

    # ------------------------------------------------------------------------------ the end

    def finish(self, record: RunRecord) -> Path:
        """Write the final attributes (status, timings) and rename the file to ``path``; returns ``path``.

        A stream never started (a run that failed before its first sample) is started here, so that
        every run gets a run file. ``FrameSinkError`` if it cannot be written (``rescue`` then).
        """
        try:
            if self._file is None:
                self.start(record)
            f = self._file
            f.add_samples(record, final=True)
            # a write cut short (an interrupt between two variables: drop the partial row), or frames kept in
            # the record because their write failed
            if not f.whole() or (record.particle_x and f.frames < len(record.frame_time)):
                self._file = self._build(self.part, record, current=f)
                f.close()
                f = self._file
            f.set_attributes(run_attributes(record, self.config))
            f.sync()
            _fsync(self.part)
            os.replace(self.part, self.path)
            f.close()
        except _WRITE_ERRORS as exc:
            raise write_error(self.path, exc) from exc
        return self.path

    def rescue(self, record: RunRecord, path: str | os.PathLike) -> Path:
        """Write the run file at another ``path`` (atomically): the record's samples and the frames the
        partial file holds (read through the open file, which survives its directory being removed)."""
        path = Path(path)
        source, opened = None, False
        if self._file is not None and self._file.nc is not None and self._file.nc.isopen():
            source = self._file.nc
        elif self.part.is_file():
            source, opened = _readable(self.part), True
        try:
            n = min(self._file.frames if self._file is not None else 0,
                    len(source.dimensions["frame"]) if source is not None else 0, record.frames_streamed)
            kept = record.kept_frames()
            with atomic_path(path, suffix=".nc.tmp") as tmp:
                new = _RunFile(tmp, record, self.config)
                try:
                    if n:
                        new.copy_frames(source, n)
                    if n == record.frames_streamed:  # then the frames whose write failed, kept in the record
                        for k, fields in enumerate(zip(*kept)):
                            new.add_frame(float(record.frame_time[n + k]), fields)
                    new.add_samples(record, final=True)
                    new.set_attributes(run_attributes(record, self.config))
                finally:
                    new.close()
        finally:
            if opened and source is not None:
                source.close()
        return path

    def close(self) -> None:
        """Close the partial file as it is (status ``partial``), e.g. when the run is abandoned."""
        if self._file is not None and self._file.nc is not None:
            try:
                self._file.close()
            except _WRITE_ERRORS:
                pass


def after_write_failure(path: str | os.PathLike, written: Path | None, checkpoint: Path) -> str:
    """What a run stopped by a failed write (``record.WRITE_FAILED``) left, and how to continue it."""
    kept = []
    if written is not None:
        kept.append(f"the run file {written} (everything the run had)")
    part = part_path_for(path)
    if part.exists():
        kept.append(f"the partial run file {part}")
    if checkpoint.exists():
        kept.append(f"the checkpoint {checkpoint}")
        how = f"fix the cause (free space, quota, the device), then continue with: isph run --resume {checkpoint}"
    else:
        how = "no checkpoint could be written: fix the cause (free space, quota, the device), then run it again"
    return f"kept: {'; '.join(kept) if kept else 'nothing'}; {how}"


__all__ = ["RunFileStream", "part_path_for", "write_error", "after_write_failure", "PART_SUFFIX", "PARTIAL"]
