"""What ``isph run`` shows while it works: a start-up summary, live progress, an end summary.

Everything goes to standard error, so standard output stays free for data. On a terminal the progress
is a live bar; when standard error is not a terminal (a batch job's log) a start line, a progress line every
5 % of the simulated time and an end line, each complete on its own; with ``--quiet`` only the start and end
lines.
"""

from __future__ import annotations

import math
from pathlib import Path

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn
from rich.table import Table

from .config.models import CaseConfig
from .output.summary import divergence_summary, resolution_label
from .record import ProgressInfo, RunRecord


def format_duration(seconds: float) -> str:
    if seconds is None or not math.isfinite(seconds):
        return "?"
    seconds = max(0.0, seconds)
    if seconds < 60:
        return f"{seconds:.1f} s"
    minutes, s = divmod(int(round(seconds)), 60)
    hours, m = divmod(minutes, 60)
    return f"{hours}:{m:02d}:{s:02d}" if hours else f"{m}:{s:02d}"


def _rate(value: float) -> str:
    return f"{value:.3g}" if value and math.isfinite(value) else "?"


def particle_steps_per_s(record: RunRecord) -> float:
    stepping = record.wall_time_s - record.compile_time_s
    return record.particles * record.steps / stepping if record.steps and stepping > 0 else float("nan")


def total_particles(setup: dict) -> int | None:
    """Particle count from ``describe_setup``'s dict: a number, or a mapping of counts by phase."""
    value = setup.get("particles")
    if isinstance(value, dict):
        return int(sum(v for v in value.values() if isinstance(v, (int, float))))
    if isinstance(value, (int, float)):
        return int(value)
    return None


def _flat_items(mapping: dict, prefix: str = ""):
    for key, value in mapping.items():
        if isinstance(value, dict):
            yield from _flat_items(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


def _show(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, int) and not isinstance(value, bool):
        return f"{value:,}"
    if isinstance(value, (list, tuple)):
        return "(" + ", ".join(_show(v) for v in value) + ")"
    return str(value)


def final_positions(record: RunRecord) -> str:
    if not record.time:
        return "no samples"
    t = record.time[-1]
    three = len(record.body_z) == len(record.time)  # a 3-D run: z too
    parts = [f"{name} ({record.body_x[-1][k]:.4f}, {record.body_y[-1][k]:.4f}"
             + (f", {record.body_z[-1][k]:.4f}" if three else "") + ")" for k, name in enumerate(record.body_names)]
    return f"at t = {t:.4g}: " + (", ".join(parts) if parts else "no bodies")


class RunReporter:
    """Progress callback and summaries for one run; use as a context manager around the simulation."""

    LINE_EVERY = 0.05  # without a terminal (and without --quiet): a progress line every 5 % of the run

    def __init__(self, *, quiet: bool = False, console: Console | None = None):
        self.console = console or Console(stderr=True, highlight=False)
        self.live = not quiet and self.console.is_terminal
        self.lines = not quiet and not self.live
        self._next_line = self.LINE_EVERY
        self._progress: Progress | None = None
        self._task = None
        self._end = "?"
        self._base: ProgressInfo | None = None  # the first report, after the first (compiling) step
        self._config: CaseConfig | None = None

    def eta_s(self, info: ProgressInfo) -> float:
        """Remaining wall time from the rate since the first report, which comes after the first step: that
        step compiles the solver (a minute and more), and counting it put the first ETAs ten times too high.
        Unknown (nan) at the first report itself."""
        if info.fraction >= 1.0:
            return 0.0
        if self._base is None:
            self._base = info
            return float("nan")
        spent, done = info.elapsed_s - self._base.elapsed_s, info.fraction - self._base.fraction
        return spent * (1.0 - info.fraction) / done if done > 0 and spent >= 0 else float("nan")

    def rate(self, info: ProgressInfo) -> float:
        """Particle-steps per second since the first report (the run's own average before it)."""
        base = self._base
        if base is None or base is info or info.elapsed_s <= base.elapsed_s:
            return info.particle_steps_per_s
        return info.particles * (info.step - base.step) / (info.elapsed_s - base.elapsed_s)

    def _line(self, text: str) -> None:
        self.console.print(text, markup=False, highlight=False, soft_wrap=True)

    # -- start
    def start(self, *, config_path: Path, config: CaseConfig, setup: dict, output_path: Path) -> None:
        self._end = f"{config.time.end:g}"
        self._config = config
        n = total_particles(setup)
        count = f"{n:,} particles, " if n is not None else ""
        label = f"{config.case} from " if config.case else ""
        self._line(f"isph run: {label}{config_path}: {count}t_end = {config.time.end:g}, "
                   f"scheme {config.numerics.scheme.value}, λ_μ = {config.numerics.viscosity_ratio:g}, "
                   f"{resolution_label(config)}/Δx = {config.numerics.resolution:g} -> {output_path}")
        if not self.live:
            return
        table = Table(title="set-up", title_justify="left", show_header=False, box=None, pad_edge=False)
        table.add_column(style="bold")
        table.add_column()
        for key, value in _flat_items(setup):
            table.add_row(key, _show(value))
        self.console.print(table)

    # -- progress
    def __enter__(self):
        if self.live:
            self._progress = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                TextColumn("t = {task.fields[t]} / {task.fields[end]}"),
                TextColumn("step {task.fields[step]}"),
                TextColumn("dt {task.fields[dt]}"),
                TextColumn("{task.fields[rate]} particle-steps/s"),
                TextColumn("ETA {task.fields[eta]}"),
                console=self.console, auto_refresh=False, transient=False,
            )
            self._progress.start()
            self._task = self._progress.add_task("compiling, then stepping", total=1.0, t="0", end=self._end,
                                                 step="0", dt="?", rate="?", eta="?")
            self._progress.refresh()
        return self

    def __exit__(self, *exc):
        if self._progress is not None:
            self._progress.stop()
            self._progress = None
        return False

    def update(self, info: ProgressInfo) -> None:
        eta, rate = format_duration(self.eta_s(info)), _rate(self.rate(info))
        if self.lines and info.fraction >= self._next_line - 1e-12:
            while self._next_line <= info.fraction + 1e-12:
                self._next_line += self.LINE_EVERY
            self._line(f"isph run: {100 * info.fraction:3.0f} %  t = {info.time:.4g} / {info.end_time:g}, "
                       f"step {info.step:,}, dt {info.dt:.3g}, {rate} particle-steps/s, "
                       f"ETA {eta}")
        if self._progress is None:
            return
        self._progress.update(
            self._task, description="running", completed=info.fraction,
            t=f"{info.time:.4g}", end=f"{info.end_time:g}", step=f"{info.step:,}", dt=f"{info.dt:.3g}",
            rate=rate, eta=eta,
        )
        self._progress.refresh()

    def note(self, text: str) -> None:
        """A message in the middle of a run (Ctrl-C received, ...), printed above the live bar."""
        self._line(text)

    # -- end
    def finish(self, record: RunRecord, output_path: Path | None) -> None:
        where = str(output_path) if output_path else "NOT WRITTEN"
        rate = particle_steps_per_s(record)
        divergence = (divergence_summary(record.time, record.max_divergence, self._config,
                                         record.mean_divergence or None)
                      if self._config is not None else None)
        if not self.live:
            self._line(f"isph run: {record.status}: {record.steps:,} steps, wall {format_duration(record.wall_time_s)}"
                       f" (compile {format_duration(record.compile_time_s)}), {_rate(rate)} particle-steps/s; "
                       f"{final_positions(record)} -> {where}")
            if divergence is not None:
                self._line(f"isph run: ∇·u: {divergence[0]}" + (" (docs/render.md, Incompressibility)"
                                                                 if divergence[1] else ""))
            return
        table = Table(title="result", title_justify="left", show_header=False, box=None, pad_edge=False)
        table.add_column(style="bold")
        table.add_column()
        table.add_row("status", record.status)
        table.add_row("steps", f"{record.steps:,}")
        table.add_row("simulated time", f"{record.time[-1]:.6g}" if record.time else "-")
        table.add_row("wall time", format_duration(record.wall_time_s))
        table.add_row("of which compile", format_duration(record.compile_time_s))
        table.add_row("particle-steps/s", _rate(rate))
        for phase, seconds in (record.phase_times_s or {}).items():
            table.add_row(f"time in {phase}", format_duration(seconds))
        for k, name in enumerate(record.body_names):
            if record.time and len(record.body_z) == len(record.time):
                table.add_row(f"{name} final", f"x = {record.body_x[-1][k]:.5f}, y = {record.body_y[-1][k]:.5f}, "
                                               f"z = {record.body_z[-1][k]:.5f}, w = {record.body_w[-1][k]:.5f}")
            elif record.time:
                table.add_row(f"{name} final", f"x = {record.body_x[-1][k]:.5f}, y = {record.body_y[-1][k]:.5f}, "
                                               f"u = {record.body_u[-1][k]:.5f}, v = {record.body_v[-1][k]:.5f}")
        if divergence is not None:
            table.add_row("∇·u", divergence[0])
        table.add_row("run file", where)
        self.console.print(table)
        if divergence is not None and divergence[1]:
            self._line("isph run: ∇·u above the warning threshold: the pressure projection leaves the flow "
                       "compressible here (docs/render.md, Incompressibility)")

