"""The ``isph`` command line: parses arguments, calls one function per command, maps outcomes to exit codes.

Exit codes (README.md, "Exit codes"): 0 done; 1 the simulation failed or was interrupted, and the run file
holds what it had; 2 bad input (config, arguments, unreadable file, unwritable output, a completed run file
in the way), with a message naming the file, the key and what is allowed, and nothing written.

The solver (numba) is loaded in one place, ``load_solver``, called by ``run`` after the input has been
checked, so that ``validate`` and every error path answer in a fraction of a second. (``isph sweep`` runs
its cases through ``studies.sweep.run_case``, which loads the solver in its worker processes.)
"""

from __future__ import annotations

import datetime as _dt
import importlib
import os
import signal
import sys
import tempfile
import threading
from pathlib import Path
from typing import List, Optional

import typer
import yaml

from .config.errors import ConfigError
from .config.identity import config_hash, resolved_yaml
from .config.loading import config_from_mapping, load_any, load_case
from .config.overrides import parse_set_options
from .config.study import Study, load_study

EXIT_DONE, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2

app = typer.Typer(
    name="isph",
    help="Incompressible SPH for rigid bodies in viscous fluid (Tofighi et al., J. Comput. Phys. 297, 2015).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _fail(error: Exception | str) -> typer.Exit:
    """Print a user error on stderr and return the exit for bad input (raise it)."""
    print(f"error: {error}", file=sys.stderr)
    return typer.Exit(EXIT_BAD_INPUT)


# ------------------------------------------------------------------------------------------- output


def default_output_path(config_path: Path, configured: str | None) -> Path:
    """``output.path`` of the config if set, else ``<config stem>.nc``; relative paths from the working directory."""
    return Path(configured) if configured else Path.cwd() / f"{config_path.stem}.nc"


def check_output_path(path: Path, *, origin: str) -> None:
    """Fail before any work when the run file could not be written at ``path``.

    Probed by creating (and removing) a file the way the writer will, in the same directory: permission
    bits alone do not tell (a root user, a read-only mount).
    """
    label = f"{origin} {path}"
    if path.is_dir():
        raise ConfigError(label, "", "is a directory; give a file name such as run.nc")
    parent = path.parent
    if not parent.exists():
        raise ConfigError(label, "", f"the directory {parent} does not exist",
                          hint="create it first, or choose another -o")
    if not parent.is_dir():
        raise ConfigError(label, "", f"{parent} is not a directory")
    try:
        fd, probe = tempfile.mkstemp(dir=parent, prefix=f".{path.stem}.", suffix=".nc.tmp")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ConfigError(label, "", f"cannot write in {parent}: {exc.strerror or exc}",
                          hint="choose a writable directory with -o") from None


def check_not_completed(path: Path, *, origin: str) -> None:
    """Fail when ``path`` holds a completed run file (or a file that is not a run file at all): a rerun
    with the same output would replace it. An interrupted or failed run file is replaced: that run is
    being done again."""
    if not path.exists():
        return
    from .output.runfile import RunFileError, read_run_file

    label = f"{origin} {path}"
    hint = "give --overwrite to replace it, or another output path with -o"
    try:
        with read_run_file(path) as ds:
            status, steps = str(ds.attrs.get("status", "")), ds.attrs.get("steps", "?")
    except RunFileError:
        raise ConfigError(label, "", "exists and is not an isph run file", hint=hint) from None
    if status == "completed":
        raise ConfigError(label, "", f"holds a completed run ({steps} steps)", hint=hint)


def _rescue_paths(path: Path) -> list[Path]:
    stamp = _dt.datetime.now().strftime("%Y%m%dT%H%M%S")
    name = f"{path.stem}.rescued-{stamp}.nc"
    return [path, Path.cwd() / name, Path(tempfile.gettempdir()) / name]


def _finish_or_rescue(stream, record, path: Path, reporter) -> Path | None:
    """Finish the streamed run file; if that fails after a long run, write it beside the working
    directory, then in /tmp, with what the partial file holds."""
    try:
        return stream.finish(record)
    except OSError as exc:
        reporter.note(f"isph run: could not write {path}: {exc.strerror or exc}")
    for candidate in _rescue_paths(path)[1:]:
        try:
            return stream.rescue(record, candidate)
        except (OSError, RuntimeError) as exc:
            reporter.note(f"isph run: could not write {candidate}: {getattr(exc, 'strerror', None) or exc}")
    return None


# ------------------------------------------------------------------------------------------ signals


class StopRequest:
    """Ctrl-C (SIGINT) or SIGTERM asks the simulation to stop after its current step and keep what it has.

    A second Ctrl-C abandons the run at once, without a run file; the last periodic checkpoint stays.
    """

    def __init__(self, reporter):
        self._event = threading.Event()
        self._reporter = reporter
        self._previous: dict = {}

    def __call__(self) -> bool:
        return self._event.is_set()

    def _handle(self, signum, frame):
        if self._event.is_set():
            signal.signal(signal.SIGINT, signal.default_int_handler)
            raise KeyboardInterrupt
        self._event.set()
        self._reporter.note("isph run: stop requested; finishing the current step and writing the run file "
                            "(Ctrl-C again abandons the run without writing)")

    def __enter__(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc):
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        return False


# ------------------------------------------------------------------------------------------ commands


def _set_threads(threads: int | None) -> None:
    if threads is None:
        return  # numba's default, which honours NUMBA_NUM_THREADS
    import numba

    limit = numba.config.NUMBA_NUM_THREADS
    if threads > limit:
        raise ConfigError("--threads", "", f"{threads} is more than the {limit} threads available",
                          hint=f"allowed: 1 to {limit} (raise the limit with NUMBA_NUM_THREADS)")
    numba.set_num_threads(threads)


def load_solver():
    """The solver module (numba kernels, compiled or read from numba's cache on first use).

    The one place the command line loads it, after the input has been checked; tests put a stand-in
    under the same module name.
    """
    return importlib.import_module("isphcli.simulation")


def _goes_further(before, after) -> bool:
    """Whether the run of config ``after`` goes beyond that of ``before``: a later end or more steps."""
    more_steps = before.time.max_steps is not None and (after.time.max_steps is None
                                                        or after.time.max_steps > before.time.max_steps)
    return after.time.end > before.time.end or more_steps


def _final_checkpoint_of(run_file: str, resume: str | None) -> Path:
    """The final checkpoint kept beside the completed run file ``run_file`` (``isph run --continue``)."""
    from .output import checkpoint as ckpt

    label = f"--continue {run_file}"
    if resume is not None:
        raise ConfigError(label, "", "give --continue RUN.nc or --resume CHECKPOINT, not both")
    if not Path(run_file).is_file():
        raise ConfigError(label, "", "no such run file")
    path = ckpt.checkpoint_path_for(run_file)
    if not path.exists():
        raise ConfigError(label, "", f"there is no final checkpoint {path} beside it",
                          hint="a completed isph run keeps one unless run with --no-final-checkpoint (isph sweep's "
                               "cases and runs of earlier versions keep none); without it, run the case again with "
                               "the later time.end")
    return path


def _abandoned_message(checkpoint_path: Path, resume: str | None, part: Path | None = None) -> str:
    """What is left after a second Ctrl-C: the partial run file, the last periodic checkpoint if one was written."""
    text = "isph run: abandoned by a second Ctrl-C; no run file written"
    if part is not None and part.exists():
        text += f" (what it had written is in {part}, status partial)"
    if checkpoint_path.exists():
        return (f"{text}; the last periodic checkpoint {checkpoint_path} is still there: continue with "
                f"isph run --resume {checkpoint_path}")
    if resume is not None and Path(resume).exists():
        return (f"{text}; the checkpoint it was resumed from, {resume}, is still there: continue with "
                f"isph run --resume {resume}")
    return f"{text} and no checkpoint (--checkpoint-every MINUTES writes them periodically)"


@app.command()
def run(
    config: Optional[str] = typer.Argument(None, metavar="CONFIG",
                                           help="case config file (YAML); optional with --resume"),
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="OUT.nc",
                                         help="run file to write (default: output.path of the config, "
                                              "else <config stem>.nc here)"),
    set_: Optional[List[str]] = typer.Option(None, "--set", metavar="KEY=VALUE",
                                             help="override a config key, e.g. --set numerics.viscosity_ratio=100"),
    threads: Optional[int] = typer.Option(None, "--threads", min=1, help="numba threads (default: NUMBA_NUM_THREADS)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="only a start and an end line, no live progress"),
    checkpoint_every: Optional[float] = typer.Option(
        None, "--checkpoint-every", metavar="MINUTES", min=0.0,
        help="write a checkpoint <run>.ckpt.npz beside the run file this often (wall time); one is always "
             "written when the run is stopped"),
    resume: Optional[str] = typer.Option(None, "--resume", metavar="CHECKPOINT",
                                         help="continue the run saved in CHECKPOINT "
                                              "(its config, unless CONFIG is given)"),
    overwrite: bool = typer.Option(False, "--overwrite",
                                   help="replace a completed run file at the output path (refused otherwise)"),
    continue_: Optional[str] = typer.Option(
        None, "--continue", metavar="RUN.nc",
        help="continue the completed run RUN.nc to a later end (--set time.end=T) from the final checkpoint "
             "kept beside it, RUN.ckpt.npz; the same as --resume RUN.ckpt.npz"),
    final_checkpoint: bool = typer.Option(
        True, "--final-checkpoint/--no-final-checkpoint",
        help="keep a checkpoint <run>.ckpt.npz beside a completed run file, to continue it to a later end"),
) -> None:
    """Run one simulation and write its run file (NetCDF-4)."""
    from .output import checkpoint as ckpt
    from .output.stream import RunFileStream, after_write_failure
    from .record import WRITE_FAILED, FrameSinkError, resumable

    try:
        if config is None and resume is None and continue_ is None:
            raise ConfigError("isph run", "CONFIG", "missing argument",
                              hint="give a case config, or --resume CHECKPOINT, or --continue RUN.nc")
        if continue_ is not None:
            resume = str(_final_checkpoint_of(continue_, resume))
        changed: list[str] = []
        if resume is not None:
            try:
                saved = ckpt.load_checkpoint(resume)
            except ckpt.CheckpointError as exc:
                raise ConfigError("--resume", "", str(exc)) from None
            if config is None:
                overrides = parse_set_options(set_)
                # only the keys a continuation may change pass check_continuation below
                case = config_from_mapping(yaml.safe_load(saved.config_yaml), overrides, file=resume) \
                    if overrides else ckpt.config_of(saved)
                config_path = Path(resume)
            else:
                config_path = Path(config)
                case = load_case(config_path, parse_set_options(set_))
            try:
                changed = ckpt.check_continuation(saved, case, resume)
            except ckpt.CheckpointError as exc:
                raise ConfigError("--resume", "", str(exc)) from None
        else:
            config_path = Path(config)
            case = load_case(config_path, parse_set_options(set_))
        if output is not None:
            out_path, origin = Path(output), "-o"
        elif resume is not None and config is None:
            out_path, origin = ((Path(case.output.path) if case.output.path else ckpt.run_path_for(resume)),
                                "output path")
        else:
            out_path, origin = default_output_path(config_path, case.output.path), "output path"
        check_output_path(out_path, origin=origin)
        checkpoint_path = ckpt.checkpoint_path_for(out_path)
        stream = RunFileStream(out_path, case, sources=[ckpt.run_path_for(resume)] if resume is not None else [],
                               source_config=ckpt.config_of(saved) if changed else None)
        if resume is not None:
            try:
                stream.check_resume(saved)
            except ckpt.CheckpointError as exc:
                raise ConfigError("--resume", "", f"{resume}: {exc}") from None
        _set_threads(threads)
        # a run continued to a later end replaces its own run file, which it holds as its first part
        extends = bool(changed) and _goes_further(ckpt.config_of(saved), case) \
            and out_path.resolve() == ckpt.run_path_for(resume).resolve()
        if not overwrite and not extends:
            check_not_completed(out_path, origin=origin)
        simulation = load_solver()
        try:
            initial = simulation.build_setup(case)
            setup = simulation.describe_setup(case, initial)
        except NotImplementedError as exc:
            raise ConfigError(config_path, "", f"this case cannot be run by this version: {exc}") from None
    except ConfigError as exc:
        raise _fail(exc) from None

    from .progress import RunReporter

    reporter = RunReporter(quiet=quiet)
    reporter.start(config_path=config_path, config=case, setup=setup, output_path=out_path)
    try:
        with StopRequest(reporter) as stop:
            with reporter:
                record = simulation.run_simulation(
                    case, progress=reporter.update, should_stop=stop, checkpoint_path=checkpoint_path,
                    checkpoint_every_s=checkpoint_every * 60.0 if checkpoint_every else None,
                    resume_from=saved if resume is not None else None, setup=initial, sink=stream,
                    final_checkpoint=final_checkpoint)
            del initial
            # Still inside StopRequest: a Ctrl-C now does not cut the write short (a second one would).
            written = _finish_or_rescue(stream, record, out_path, reporter)
    except KeyboardInterrupt:
        stream.close()
        print(_abandoned_message(checkpoint_path, resume, stream.part), file=sys.stderr)
        raise typer.Exit(130) from None
    except FrameSinkError as exc:  # raised only when the run file could not be started: nothing computed
        kept = f"; the checkpoint {resume} is as it was" if resume is not None else ""
        print(f"isph run: could not start the run file {exc}; nothing was computed{kept}", file=sys.stderr)
        raise typer.Exit(EXIT_FAILED) from None
    reporter.finish(record, written)
    if record.status.startswith(WRITE_FAILED):
        reporter.note(f"isph run: {after_write_failure(out_path, written, checkpoint_path)}")
    elif written is not None and record.status == "completed" and checkpoint_path.exists() \
            and record.attrs.get("final_checkpoint_time") is not None:
        size = checkpoint_path.stat().st_size / 2 ** 20
        reporter.note(f"isph run: final checkpoint {checkpoint_path} ({size:.3g} MiB, the state at t = "
                      f"{record.attrs['final_checkpoint_time']:.6g}); continue to a later end with: "
                      f"isph run --continue {written} --set time.end=T")
    elif written is not None and not resumable(record.status):
        # complete, or failed (a resumed run would fail the same way): the checkpoint beside the run file
        # is spent; one given to --resume from elsewhere is left where it is
        checkpoint_path.unlink(missing_ok=True)
    elif checkpoint_path.exists():
        reporter.note(f"isph run: checkpoint {checkpoint_path}; continue with: isph run --resume {checkpoint_path}")
    if written is None:
        raise typer.Exit(EXIT_FAILED)
    raise typer.Exit(EXIT_DONE if record.status == "completed" else EXIT_FAILED)


@app.command()
def validate(
    config_or_study: str = typer.Argument(..., metavar="CONFIG_OR_STUDY", help="case config or study file (YAML)"),
    set_: Optional[List[str]] = typer.Option(None, "--set", metavar="KEY=VALUE",
                                             help="override a config key, as for isph run (every case of a study)"),
) -> None:
    """Check a case config or a study and print the resolved config(s), every default filled in."""
    path = config_or_study
    try:
        loaded = load_any(path, parse_set_options(set_))
    except ConfigError as exc:
        raise _fail(exc) from None
    if isinstance(loaded, Study):
        for case in loaded.cases:
            sys.stdout.write(f"--- # case {case.case_id}, config_hash {config_hash(case.config)}\n")
            sys.stdout.write(resolved_yaml(case.config))
        # the YAML is block-buffered when piped: out first, or the status lands in the middle of a line of it
        sys.stdout.flush()
        print(f"ok: {path}: study {loaded.name!r}, {len(loaded.cases)} case(s) from {loaded.base_path}: "
              + ", ".join(c.case_id for c in loaded.cases), file=sys.stderr)
    else:
        sys.stdout.write(resolved_yaml(loaded))
        sys.stdout.flush()
        groups = ", ".join(f"{k} = {v:.6g}" for k, v in loaded.dimensionless_groups().items())
        n = len(loaded.bodies)
        bodies = "no bodies" if n == 0 else "1 body" if n == 1 else f"{n} bodies"
        label = f"case {loaded.case}" if loaded.case else "no case label"
        print(f"ok: {path}: {label}, {bodies}, {groups}; "
              f"config_hash {config_hash(loaded)}", file=sys.stderr)


@app.command()
def sweep(
    study: str = typer.Argument(..., metavar="STUDY", help="study file (YAML)"),
    output: Optional[str] = typer.Option(None, "-o", "--output", metavar="DIR",
                                         help="output directory (default: out/<study name> beside the study file)"),
    jobs: Optional[int] = typer.Option(None, "--jobs", "-j", min=1,
                                       help="local worker processes (default: number of cores)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            help="Dask distributed scheduler, e.g. tcp://host:8786 "
                                                 "(default: local processes)"),
    set_: Optional[List[str]] = typer.Option(None, "--set", metavar="KEY=VALUE",
                                             help="override a config key in every case"),
    checkpoint_every: float = typer.Option(10.0, "--checkpoint-every", metavar="MINUTES", min=0.0,
                                           help="checkpoint each running case this often (wall time); "
                                                "0: only when stopped"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="only start, per-case and end lines"),
    threads: Optional[int] = typer.Option(None, "--threads", min=1,
                                          help="numba threads per case (default: the cores shared among the workers)"),
) -> None:
    """Run every case of a study (skipping complete, unchanged ones); write DIR/runs/, DIR/sweep.json, DIR/study.nc."""
    from .studies import sweep as sweep_module

    try:
        loaded = load_study(study, parse_set_options(set_))
        out_dir = Path(output) if output else sweep_module.default_output_dir(loaded)
        if out_dir.exists() and not out_dir.is_dir():
            raise ConfigError(f"-o {out_dir}", "", "is a file; give a directory")
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
            check_output_path(out_dir / "probe.nc", origin="-o")
        except OSError as exc:
            raise ConfigError(f"-o {out_dir}", "", f"cannot create the directory: {exc.strerror or exc}") from None
        if scheduler is not None and "://" not in scheduler:
            raise ConfigError("--scheduler", "", f"{scheduler!r} is not a scheduler address",
                              hint="expected tcp://HOST:PORT (what `dask scheduler` prints)")
        result = sweep_module.sweep(loaded, out_dir, jobs=jobs, scheduler=scheduler,
                                    checkpoint_every_s=checkpoint_every * 60.0 if checkpoint_every > 0 else None,
                                    quiet=quiet, threads=threads)
    except ConfigError as exc:
        raise _fail(exc) from None
    except sweep_module.SweepLocked as exc:
        raise _fail(exc) from None
    counts: dict[str, int] = {}
    for entry in result.summaries.values():
        status = str(entry.get("status", "?")).split(":")[0]
        counts[status] = counts.get(status, 0) + 1
    tally = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
    where = result.study_file or (result.out_dir / "sweep.json")
    print(f"isph sweep: {tally}" + (f"; failed or unfinished: {', '.join(result.failed)}" if result.failed else "")
          + f" -> {where}", file=sys.stderr)
    raise typer.Exit(EXIT_FAILED if result.failed else EXIT_DONE)


@app.command()
def report(
    paths: Optional[List[str]] = typer.Argument(None, metavar="PATH...",
                                                help="run files, study files or sweep directories"),
    csv_path: Optional[str] = typer.Option(None, "--csv", metavar="FILE",
                                           help="write the table as CSV (its directory is created)"),
    plots: Optional[str] = typer.Option(None, "--plots", metavar="DIR", help="write the figures as PNG into DIR"),
    sample_time: Optional[float] = typer.Option(None, "--sample-time", metavar="T",
                                                help="time at which the table is read "
                                                     "(default: the study's sample_time)"),
    reference: Optional[str] = typer.Option(None, "--reference", metavar="NAME",
                                            help="published values to compare with: table1, ten_cate, ... "
                                                 "(default: the study's; a ten Cate run's is ten_cate)"),
    quantity: Optional[List[str]] = typer.Option(
        None, "--quantity", metavar="NAME",
        help="a quantity for the table, its observed order in a resolution or CFL study, and its figures: "
             "x_c, y_c, u_c, v_c, omega, theta, f_x, f_y, torque, or a series name (body_omega, body_gap, "
             "kinetic_energy, ...); repeat for more (default orders: y_c, v_c; omega, theta of a rotating body)"),
    page: Optional[str] = typer.Option(None, "--page", metavar="PAGE.md",
                                       help="rewrite the generated tables of a results page (docs/results.md) from "
                                            "the stored report tables they name (studies/results/); no PATH"),
    check: bool = typer.Option(False, "--check", help="with --page: only compare; exit 1 if a table differs"),
) -> None:
    """Tables and figures from run or study files (never runs anything); the table also goes to standard output."""
    from .studies import report as rep
    from .studies.published import REFERENCES

    if page is not None or check:
        _report_page(page, check, paths)
    if not paths:
        raise _fail(ConfigError("PATH...", "", "no run file, study file or sweep directory given",
                                hint="isph report RUN.nc..., or isph report --page docs/results.md"))
    try:
        if reference is not None and reference not in REFERENCES:
            raise ConfigError("--reference", "", f"{reference!r} is not a known reference",
                              hint=f"allowed values: {', '.join(REFERENCES)}")
        for option, target in (("--csv", csv_path), ("--plots", plots)):
            if target is None:
                continue
            parent = Path(target).parent if option == "--csv" else Path(target)
            if option == "--csv" and Path(target).is_dir():
                raise ConfigError(f"--csv {target}", "", "is a directory; give a file name such as table1.csv")
            if option == "--csv" and parent.exists() and not parent.is_dir():
                raise ConfigError(f"--csv {target}", "", f"{parent} is a file; give a directory for the table")
            if option == "--plots" and parent.exists() and not parent.is_dir():
                raise ConfigError(f"--plots {target}", "", "is a file; give a directory")
        try:
            quantities = rep.quantity_columns(quantity or [])
            data = rep.read_inputs(paths, lambda m: print(f"isph report: skipped {m}", file=sys.stderr),
                                   sample_time=sample_time, reference=reference)
            data.quantities = quantities
            rep.check_recorded(data)
        except rep.ReportError as exc:
            raise _fail(exc) from None
        if data.sample_time is None:
            print("isph report: no sample time given (--sample-time): each case is read at its last sample",
                  file=sys.stderr)
        if reference is None and data.reference == "ten_cate":
            print("isph report: compared with ten Cate et al. (2002), the 3-D case's benchmark (docs/cases.md, "
                  "ten Cate)", file=sys.stderr)
        columns, rows = rep.build_table(data)
        print(rep.text_table(columns, rows))
        settling = rep.settling_text(data)
        if settling is not None:
            print(f"\nsettling series (speed = −w, positive downwards; gap to the bottom):\n\n{settling}")
        uq = rep.uq_tables(data, rows)
        if uq is not None:
            from .studies.uq import design_note

            stat_columns, stats, index_columns, index = uq
            print(f"\n{design_note(data.sample)}\n")
            head = index_columns[:index_columns.index("quantity") + 1]
            print(rep.text_table(stat_columns, stats, keys=head))
            print()
            print(rep.text_table(index_columns, index, keys=head + ["parameter"]))
        try:
            if csv_path:
                Path(csv_path).parent.mkdir(parents=True, exist_ok=True)  # as --plots creates its directory
                rep.write_csv(Path(csv_path), columns, rows)
                print(f"isph report: {len(rows)} row(s) -> {csv_path}", file=sys.stderr)
                series_columns, series_rows = rep.settling_table(data.cases)
                if series_rows:
                    target = rep.settling_csv_path(Path(csv_path))
                    rep.write_csv(target, series_columns, series_rows)
                    print(f"isph report: {len(series_rows)} row(s) -> {target}", file=sys.stderr)
                if uq is not None:
                    for target, (cols, table) in zip(rep.uq_csv_paths(Path(csv_path)), ((stat_columns, stats),
                                                                                      (index_columns, index))):
                        rep.write_csv(target, cols, table)
                        print(f"isph report: {len(table)} row(s) -> {target}", file=sys.stderr)
            if plots:
                figures = rep.write_figures(data, Path(plots))
                print(f"isph report: {len(figures)} figure(s) -> {plots}: "
                      + ", ".join(f.name for f in figures), file=sys.stderr)
        except OSError as exc:
            raise ConfigError(exc.filename or csv_path or plots, "",
                              f"cannot be written: {exc.strerror or exc}") from None
    except ConfigError as exc:
        raise _fail(exc) from None


def _report_page(page: str | None, check: bool, paths) -> None:
    """``isph report --page PAGE [--check]``: the generated tables of a results page, from the stored report tables
    (paths relative to the repository holding the page, the parent of its docs/ directory)."""
    from .studies import results_page

    if page is None:
        raise _fail(ConfigError("--check", "", "needs --page", hint="isph report --page docs/results.md --check"))
    if paths:
        raise _fail(ConfigError("--page", "", "takes no PATH", hint="isph report --page docs/results.md"))
    path = Path(page).resolve()
    root = path.parent.parent if path.parent.name == "docs" else path.parent
    try:
        changed = results_page.update_page(path, root, check=check)
    except results_page.PageError as exc:
        raise _fail(ConfigError(page, "", str(exc))) from None
    if check and changed:
        print(f"isph report: {page}: generated table(s) {', '.join(changed)} differ from the stored runs; "
              f"regenerate with: isph report --page {page}", file=sys.stderr)
        raise typer.Exit(EXIT_FAILED)
    verb = "up to date" if not changed else f"rewrote {', '.join(changed)}"
    print(f"isph report: {page}: {verb}", file=sys.stderr)
    raise typer.Exit(EXIT_DONE)


@app.command()
def export(
    run_file: str = typer.Argument(..., metavar="RUN.nc", help="run file with particle frames"),
    vtk: Optional[str] = typer.Option(None, "--vtk", metavar="DIR",
                                      help="directory for the .vtu files and the .pvd index"),
    grid: Optional[str] = typer.Option(None, "--grid", metavar="OUT.nc",
                                       help="NetCDF file of u, v, p, speed and vorticity on a regular grid "
                                            "(docs/render.md, Fields on a grid)"),
    spacing: Optional[float] = typer.Option(None, "--spacing", metavar="DX",
                                            help="grid spacing in L (default: the particle spacing Δx)"),
    times: Optional[str] = typer.Option(None, "--times", "-t", metavar="T1,T2,...",
                                        help="frame times for --grid (nearest stored frame), or 'all' (default)"),
) -> None:
    """Particle snapshots of a run file as VTK (.vtu per frame, .pvd collection for ParaView), and the fields
    interpolated onto a regular grid as NetCDF (for xarray)."""
    from .output.grid import GridError, export_grid
    from .output.render import RenderError, parse_times
    from .output.runfile import RunFileError
    from .output.vtk import ExportError, export_vtk

    try:
        if vtk is None and grid is None:
            raise ConfigError(run_file, "isph export", "nothing to write; give --vtk DIR, --grid OUT.nc, or both")
        if grid is None and (spacing is not None or times is not None):
            raise ConfigError(run_file, "--spacing" if spacing is not None else "--times", "applies to --grid only; "
                              "give --grid OUT.nc")
        if vtk is not None and Path(vtk).exists() and not Path(vtk).is_dir():
            raise ConfigError(f"--vtk {vtk}", "", "is a file; give a directory")
        chosen = None
        if grid is not None:
            if Path(grid).is_dir():
                raise ConfigError(f"--grid {grid}", "", "is a directory; give a file name such as fields.nc")
            if not Path(grid).resolve().parent.is_dir():
                raise ConfigError(f"--grid {grid}", "", f"the directory {Path(grid).parent} does not exist")
            try:
                chosen = parse_times(times, Path(run_file))
            except RenderError as exc:
                raise _fail(exc) from None
        if vtk is not None:
            try:
                pvd, files = export_vtk(run_file, vtk)
            except (RunFileError, ExportError) as exc:
                raise _fail(exc) from None
            except OSError as exc:
                raise ConfigError(f"--vtk {vtk}", "", f"cannot be written: {exc.strerror or exc}") from None
            print(f"isph export: {len(files)} frame(s) -> {pvd}", file=sys.stderr)
        if grid is not None:
            try:
                path, count = export_grid(run_file, grid, spacing=spacing, times=chosen)
            except (RunFileError, GridError) as exc:
                raise _fail(exc) from None
            except OSError as exc:
                raise ConfigError(f"--grid {grid}", "", f"cannot be written: {exc.strerror or exc}") from None
            print(f"isph export: {count} frame(s) on a grid -> {path}", file=sys.stderr)
    except ConfigError as exc:
        raise _fail(exc) from None


@app.command()
def render(
    run_file: str = typer.Argument(..., metavar="RUN.nc", help="run file with particle frames"),
    field: str = typer.Option("vorticity", "--field", "-f", metavar="FIELD",
                              help="vorticity, speed, pressure, dynamic_pressure or phase"),
    times: Optional[str] = typer.Option(None, "--times", "-t", metavar="T1,T2,...",
                                        help="frame times to draw (nearest stored frame), or 'all' "
                                             "(default: five frames spread over the run)"),
    out: Optional[str] = typer.Option(None, "--out", "-o", metavar="DIR",
                                      help="directory for the PNG files (default: <run stem>_<field>/ here)"),
    animate: Optional[str] = typer.Option(None, "--animate", metavar="FILE.gif|FILE.mp4",
                                          help="also write an animation of the frames (every frame unless "
                                               "--times is given); alone, without --times or --out, only it"),
    dpi: int = typer.Option(120, "--dpi", metavar="N", help="pixels per inch of the pictures"),
    fps: float = typer.Option(4.0, "--fps", metavar="N", help="frames per second of the animation"),
    range_: Optional[str] = typer.Option(None, "--range", metavar="LO,HI",
                                         help="colour-bar limits (default: from the frames drawn)"),
    relative: Optional[str] = typer.Option(None, "--relative", metavar="FLOW",
                                           help="draw the field less the undisturbed flow's: initial (the first "
                                                "frame's), shear (plane Couette) or channel (steady channel flow)"),
    streamlines: bool = typer.Option(False, "--streamlines", help="draw the velocity's streamlines on top "
                                                                  "(of u − u₀ with --relative)"),
) -> None:
    """Pictures of a run file's particle frames: a PNG per chosen frame, and an animation."""
    from .output import render as rnd

    try:
        limits = None
        if range_ is not None:
            try:
                lo, hi = (float(s) for s in range_.split(","))
            except ValueError:
                raise rnd.RenderError(f"{run_file}: --range: {range_!r} is not LO,HI (two numbers)") from None
            limits = (lo, hi)
        chosen = rnd.parse_times(times, Path(run_file))
        only_animation = animate is not None and times is None and out is None
        if chosen is None and animate is not None:
            chosen = "all"
        out_dir = None if only_animation else (Path(out) if out else rnd.default_out_dir(run_file, field, relative))
        context, progress = rnd.progress_reporter(rnd.stderr_is_terminal())
        with context:
            result = rnd.render(run_file, field_name=field, times=chosen, out_dir=out_dir, animate=animate, dpi=dpi,
                                fps=fps, limits=limits, pictures=not only_animation, progress=progress,
                                relative=relative, streamlines=streamlines)
    except rnd.RenderError as exc:
        raise _fail(exc) from None
    if result.pictures:
        print(f"isph render: {len(result.pictures)} picture(s) of {field} -> {out_dir}", file=sys.stderr)
    if result.animation is not None:
        print(f"isph render: animation of {len(result.frames)} frame(s) -> {result.animation}", file=sys.stderr)


@app.command()
def info(
    run_file: str = typer.Argument(..., metavar="RUN.nc", help="run file"),
) -> None:
    """What a run was, how it ended and the final state of its bodies (from the run file alone)."""
    from .output.info import describe
    from .output.runfile import RunFileError

    try:
        text = describe(run_file)
    except RunFileError as exc:
        raise _fail(exc) from None
    print(text)


def main() -> None:
    app(prog_name="isph")


if __name__ == "__main__":
    main()
