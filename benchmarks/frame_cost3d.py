"""What a 3-D particle frame costs: run-file bytes per frame per particle, and the wall time of writing a frame
against that of a step, on configs/tencate_quick.yaml (ten Cate E1 at d/Δx = 4) with frames on.

    python benchmarks/frame_cost3d.py [--config configs/tencate_quick.yaml] [--end 1.0] [--frame-interval 0.25]
                                      [--no-compression] [--threads N] [--json]

The run is streamed to a run file (``output.stream.RunFileStream``, as ``isph run`` writes it), whose sink is
timed around each frame (the seven particle fields appended and the file flushed) and whose ``.part`` file is
measured after each frame: the growth from one frame to the next is the frame's size on disk (the body samples
between two frames, some hundred bytes, included). A step's time is the run's wall time less the compile
time (first step less second) and the frames' write time, per step. Both are given in wall time and in the
process's CPU time (``time.process_time``), which a machine shared with other work inflates less.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isphcli.config.loading import config_from_mapping  # noqa: E402
from isphcli.output.stream import RunFileStream  # noqa: E402
from isphcli.simulation import build_setup, run_simulation  # noqa: E402


class TimedStream(RunFileStream):
    """A ``RunFileStream`` that keeps each frame's write time and the partial file's size after it."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.frame_s: list[float] = []
        self.frame_cpu_s: list[float] = []
        self.size_after: list[int] = []

    def frame(self, record, *fields) -> None:
        started, started_cpu = time.perf_counter(), time.process_time()
        super().frame(record, *fields)
        self.frame_s.append(time.perf_counter() - started)
        self.frame_cpu_s.append(time.process_time() - started_cpu)
        self.size_after.append(os.path.getsize(self.part))


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default=str(ROOT / "configs" / "tencate_quick.yaml"))
    ap.add_argument("--end", type=float, default=1.0)
    ap.add_argument("--frame-interval", type=float, default=0.25)
    ap.add_argument("--no-compression", action="store_true")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.threads:
        import numba

        numba.set_num_threads(args.threads)
    data = yaml.safe_load(Path(args.config).read_text())
    config = config_from_mapping(data, {"time.end": args.end, "time.frame_interval": args.frame_interval,
                                        "output.particle_frames": True,
                                        "output.compression": not args.no_compression}, file=args.config)
    with tempfile.TemporaryDirectory() as where:
        path = Path(where) / "run.nc"
        sink = TimedStream(path, config)
        setup = build_setup(config)
        cpu0 = time.process_time()
        record = run_simulation(config, sink=sink, setup=setup)
        run_cpu_s = time.process_time() - cpu0
        sink.finish(record)
        final_size = path.stat().st_size
    n, frames = record.particles, len(sink.frame_s)
    growth = np.diff(sink.size_after)
    frame_s = np.asarray(sink.frame_s)
    frame_cpu_s = np.asarray(sink.frame_cpu_s)
    step_s = (record.wall_time_s - record.compile_time_s - frame_s.sum()) / record.steps
    step_cpu_s = (run_cpu_s - record.compile_time_s - frame_cpu_s.sum()) / record.steps
    out = {
        "config": args.config, "particles": n, "steps": record.steps, "frames": frames,
        "compression": not args.no_compression, "status": record.status,
        "run_file_bytes": final_size,
        "bytes_per_frame": [int(g) for g in growth],
        "bytes_per_frame_per_particle": float(np.median(growth) / n) if growth.size else float("nan"),
        "uncompressed_bytes_per_frame_per_particle": 7 * 8,
        "frame_write_ms": [round(1e3 * s, 2) for s in frame_s],
        "frame_write_ms_median": float(1e3 * np.median(frame_s)),
        "step_ms": float(1e3 * step_s),
        "frame_over_step": float(np.median(frame_s) / step_s),
        "frame_write_cpu_ms_median": float(1e3 * np.median(frame_cpu_s)),
        "step_cpu_ms": float(1e3 * step_cpu_s),
        "frame_over_step_cpu": float(np.median(frame_cpu_s) / step_cpu_s),
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for key, value in out.items():
            print(f"{key}: {value}")
    return out


if __name__ == "__main__":
    main()
