"""The generated tables of docs/results.md: rendered from the stored report tables of studies/results/, never typed.

Each generated table sits in the page between ``<!-- generated: NAME -->`` and ``<!-- end generated -->``; ``BLOCKS``
names, for each NAME, the stored CSV files (written by ``isph report … --csv``) it is made from and how. ``isph
report --page docs/results.md`` rewrites every block from its files; ``isph report --page docs/results.md --check``
only compares, and the default test suite runs the comparison (tests/studies/test_results_page.py), so that the page
and the stored runs cannot disagree. Text outside the blocks is the page's own.

A Table-1 block (``Table1Block``) has one row per row of the paper's Table 1 that its files hold, in the paper's
order: the paper's y_c and v_c (from studies/published.py, checked against the copies the report wrote into each
file), and for each stored run its y_c, Δy_c = y_c − paper (in D), v_c and the report's relative difference of v_c,
(v_c − paper)/|paper| (positive: slower than the paper), or with ``speed_sign = -1`` (|v_c| − |paper|)/|paper|
(positive: faster); optionally the time the disc passes the paper's y_c and comparison (b), v_c then.

The other benchmarks' blocks: ``Table1SeriesBlock`` (one Table-1 row against a parameter, e.g. the resolution),
``SdrBlock`` (rotation in shear against the creeping-flow rate), ``CreepingBlock`` (the settling speed in creeping
flow against the box's exact Stokes speed), ``SedXiaBlock`` (the ellipse against Xia et al.) and ``UhlmannBlock``
(two discs against Uhlmann). Each takes its reference from the package (studies/published.py, the comparisons'
functions, isphcli/creeping_flow.py), checks it against the copy the report wrote into the file where there is one,
and names its files and its reference under the table. A table's ``files`` are all the files it reads.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

from .published import TABLE1

BEGIN = re.compile(r"^<!-- generated: (?P<name>[A-Za-z0-9_.-]+) -->$")
END = "<!-- end generated -->"
COMMAND = "isph report --page docs/results.md"
TABLE1_SOURCE = "Tofighi et al. 2015, Table 1"


class PageError(ValueError):
    """A page whose generated blocks cannot be read or made (an unknown name, an unclosed block, a missing file)."""


@dataclass(frozen=True)
class Run:
    label: str  # the column heading's qualifier ("isph", "before", ...)
    path: str  # the stored report table, relative to the repository root


@dataclass(frozen=True)
class Table1Block:
    runs: tuple[Run, ...]
    percent_digits: int = 1
    speed_sign: int = 1  # +1: (v_c − paper)/|paper|; −1: (|v_c| − |paper|)/|paper|
    passing: bool = True  # comparison (b): v_c when the disc passes the paper's y_c, for each run
    pass_time: bool = False  # the time of that passage, for the last run

    @property
    def files(self) -> tuple[str, ...]:
        return tuple(run.path for run in self.runs)

    def render(self, root: Path) -> str:
        tables = [(run, _read_rows(root / run.path)) for run in self.runs]
        keys = [(row.scheme, row.viscosity_ratio) for row in TABLE1
                if any(_key(row.scheme, row.viscosity_ratio) in rows for _, rows in tables)]
        single = len(self.runs) == 1
        head = ["scheme", "λ_μ", "y_c (paper)"]
        for run in self.runs:
            head += [f"y_c ({run.label})", "Δy_c / D" if single else f"Δy_c / D ({run.label})"]
        head.append("v_c (paper)")
        dv = "Δv_c / abs v_c" if self.speed_sign > 0 else "(abs v_c − abs paper) / abs paper"
        for k, run in enumerate(self.runs):
            head += [f"v_c ({run.label})", f"{dv} (a)" if single else f"(a) ({run.label})"]
            if self.pass_time and k == len(self.runs) - 1:
                head.append("t_pass" if single else f"t_pass ({run.label})")
            if self.passing:
                head.append("(b)" if single else f"(b) ({run.label})")
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for scheme, ratio in keys:
            paper = next(r for r in TABLE1 if (r.scheme, r.viscosity_ratio) == (scheme, ratio))
            cells = [scheme, f"{ratio:g}", _fixed(paper.y_c, 4)]
            found = [rows.get(_key(scheme, ratio)) for _, rows in tables]
            for (run, _), row in zip(tables, found):
                if row is None:
                    cells += ["", ""]
                    continue
                _check_paper(run, row, paper)
                cells += [_fixed(row["y_c"], 4), _signed(row["y_c"] - paper.y_c, 3)]
            cells.append(_fixed(paper.v_c, 4))
            for k, ((run, _), row) in enumerate(zip(tables, found)):
                extra = int(self.pass_time and k == len(self.runs) - 1) + int(self.passing)
                if row is None:
                    cells += [""] * (2 + extra)
                    continue
                cells += [_fixed(row["v_c"], 4), self._percent(row["rel_diff_v_c"])]
                if self.pass_time and k == len(self.runs) - 1:
                    cells.append("—" if math.isnan(row["t_pass"]) else _fixed(row["t_pass"], 2))
                if self.passing:
                    cells.append(self._percent(row["rel_diff_v_c_at_pass"]))
            lines.append("| " + " | ".join(cells) + " |")
        files = ", ".join(f"`{run.path}`" for run in self.runs)
        lines.append("")
        lines.append(f"(Generated by `{COMMAND}` from {files}; published values: {TABLE1_SOURCE}. \"—\": not "
                     "passed by the sample time.)")
        return "\n".join(lines)

    def _percent(self, value: float) -> str:
        if math.isnan(value):
            return "—"
        return _signed(100.0 * self.speed_sign * value, self.percent_digits) + " %"


# --- the other benchmarks' tables: each from its stored report tables, the published side from the package -----

@dataclass(frozen=True)
class Case:
    label: str  # the column's (or row's) heading
    path: str  # the stored report table, relative to the repository root
    match: tuple[tuple[str, str], ...] = ()  # (column, value) pairs its rows must have


def _read_table(path: Path, needed: tuple[str, ...]) -> list[dict[str, str]]:
    """The rows of a stored report table, refused when a needed column is missing."""
    try:
        with path.open(newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as exc:
        raise PageError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    for row in rows:
        missing = [c for c in needed if c not in row]
        if missing:
            raise PageError(f"{path}: no column {', '.join(missing)}")
    return rows


def _rows_of(root: Path, case: Case, needed: tuple[str, ...]) -> list[dict[str, str]]:
    rows = _read_table(root / case.path, needed + tuple(c for c, _ in case.match))
    return [row for row in rows if all(_same(row[c], v) for c, v in case.match)]


def _same(text: str, value: str) -> bool:
    try:
        return float(text) == float(value)
    except ValueError:
        return text == value


def _one(rows: list[dict[str, str]], case: Case) -> dict[str, str]:
    if len(rows) != 1:
        raise PageError(f"{case.path}: {len(rows)} rows match {dict(case.match)}, not one")
    return rows[0]


def _agree(path: str, what: str, stored: float, published: float, rel: float = 1e-5) -> None:
    """The reference value a report wrote into a stored file against the package's own."""
    if not math.isclose(stored, published, rel_tol=rel, abs_tol=1e-12):
        raise PageError(f"{path}: {what} is {stored:g} in the file, {published:g} in the package")


def _pct(value: float, digits: int) -> str:
    return "—" if math.isnan(value) else _signed(100.0 * value, digits) + " %"


def _files_note(paths, source: str, extra: str = "") -> str:
    files = ", ".join(f"`{p}`" for p in dict.fromkeys(paths))
    return f"(Generated by `{COMMAND}` from {files}; reference: {source}.{extra})"


def _table(head: list[str], body: list[list[str]]) -> list[str]:
    return (["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            + ["| " + " | ".join(cells) + " |" for cells in body])


@dataclass(frozen=True)
class Table1SeriesBlock:
    """One Table-1 row (default WHM 100) against a parameter: a column per stored run (the value of ``column``),
    the paper's value first; per case its y_c(30), Δy_c = y_c − paper (in D), v_c(30) and the report's
    (v_c − paper)/|paper|."""
    cases: tuple[Case, ...]
    column: str  # the CSV column whose values head the columns (resolution, shifting)
    heading: str
    scheme: str = "WHM"
    viscosity_ratio: float = 100.0
    names: tuple[tuple[str, str], ...] = ()  # column value -> its heading, where it is not the value itself
    only: tuple[float, ...] = ()  # the column values shown (default: all)

    @property
    def files(self) -> tuple[str, ...]:
        return tuple(c.path for c in self.cases)

    def render(self, root: Path) -> str:
        paper = next(r for r in TABLE1 if (r.scheme, r.viscosity_ratio) == (self.scheme, self.viscosity_ratio))
        needed = (self.column, "y_c", "v_c", "paper_y_c", "paper_v_c", "rel_diff_v_c")
        tables = []
        for case in self.cases:
            rows = {}
            for row in _rows_of(root, case, needed):
                _agree(case.path, f"the paper's y_c of {paper.scheme} {paper.viscosity_ratio:g}",
                       float(row["paper_y_c"]), paper.y_c, 0.0)
                _agree(case.path, f"the paper's v_c of {paper.scheme} {paper.viscosity_ratio:g}",
                       float(row["paper_v_c"]), paper.v_c, 0.0)
                rows[float(row[self.column])] = row
            tables.append(rows)
        keys = sorted({k for rows in tables for k in rows})
        if self.only:
            keys = [k for k in keys if k in self.only]
        names = {float(v): n for v, n in self.names}
        head = [self.heading, f"paper ({self.scheme} {self.viscosity_ratio:g})"]
        head += [names.get(k, f"{k:g}") for k in keys]
        body = []
        for quantity in ("y_c", "v_c"):
            for case, rows in zip(self.cases, tables):
                tag = f", {case.label}" if case.label else ""
                ref = paper.y_c if quantity == "y_c" else paper.v_c
                body.append([f"{quantity}(30){tag}", _fixed(ref, 4)]
                            + [_fixed(float(rows[k][quantity]), 4) if k in rows else "" for k in keys])
                if quantity == "y_c":
                    body.append([f"Δy_c / D{tag}", ""]
                                + [_signed(float(rows[k]["y_c"]) - ref, 3) if k in rows else "" for k in keys])
                else:
                    body.append([f"Δv_c / abs v_c{tag}", ""]
                                + [_pct(_number(rows[k]["rel_diff_v_c"]), 1) if k in rows else "" for k in keys])
        return "\n".join(_table(head, body) + ["", _files_note(self.files, TABLE1_SOURCE)])


@dataclass(frozen=True)
class SdrBlock:
    """SDR: the steady rotation −ω/γ̇ of each stored case against the creeping-flow rate of the same channel and
    period (``creeping_flow.confined_rotation_rate``, recomputed here and checked against the file's
    ``stokes_confined``), the difference (isph − creeping)/creeping and the rate's change over the last 10."""
    case: Case

    @property
    def files(self) -> tuple[str, ...]:
        return (self.case.path,)

    def render(self, root: Path) -> str:
        from ..creeping_flow import confined_rotation_rate

        needed = ("particle_reynolds", "confinement", "height", "width", "omega_over_shear", "stokes_confined",
                  "stokes_confined_difference", "omega_change_last_10")
        head = ["Re_p = γ̇D²/ν", "D/W", "−ω/γ̇ creeping flow", "−ω/γ̇ (isph)", "difference",
                "change over the last 10"]
        body = []
        for row in _rows_of(root, self.case, needed):
            confinement = float(row["confinement"])
            creeping = confined_rotation_rate(confinement,
                                              period_over_width=float(row["width"]) / float(row["height"]))
            _agree(self.case.path, f"the creeping-flow rate at D/W = {confinement:g}",
                   float(row["stokes_confined"]), creeping)
            body.append([f"{float(row['particle_reynolds']):g}", f"{confinement:g}", _fixed(-creeping, 4),
                         _fixed(-float(row["omega_over_shear"]), 4),
                         _pct(float(row["stokes_confined_difference"]), 2),
                         f"{100.0 * float(row['omega_change_last_10']):.2f} %"])
        source = "the creeping-flow rate of the same channel and period, `isphcli/creeping_flow.py`"
        return "\n".join(_table(head, body) + ["", _files_note(self.files, source)])


@dataclass(frozen=True)
class CreepingBlock:
    """SDD in creeping flow: per resolution (and viscosity ratio) the exact Stokes speed U_S of the box
    (``comparisons.settling.stokes_settling_speed`` of ``config``, checked against the file's ``stokes_speed``)
    and, per viscous form, isph's settling speed at the sample time and its difference (isph − U_S)/U_S; with
    ``gap`` the difference between the first two forms' errors."""
    forms: tuple[Case, ...]
    config: str = "configs/sdd_creeping.yaml"
    gap: bool = False

    @property
    def files(self) -> tuple[str, ...]:
        return tuple(c.path for c in self.forms) + (self.config,)

    def render(self, root: Path) -> str:
        import yaml

        from .comparisons.settling import stokes_settling_speed

        try:
            exact = stokes_settling_speed(yaml.safe_load((root / self.config).read_text(encoding="utf-8")))
        except OSError as exc:
            raise PageError(f"{root / self.config}: cannot be read ({exc.strerror or exc})") from None
        needed = ("resolution", "settling_speed", "stokes_speed", "stokes_difference")
        tables = []
        for case in self.forms:
            rows = {}
            for row in _rows_of(root, case, needed):
                _agree(case.path, "the Stokes speed U_S", float(row["stokes_speed"]), exact)
                rows[(float(row["resolution"]), float(row.get("viscosity_ratio") or 100.0))] = row
            tables.append(rows)
        keys = list(dict.fromkeys(k for rows in tables for k in rows))
        head = ["D/Δx", "U_S (exact)"] + [f"{c.label}: speed, difference" for c in self.forms]
        if self.gap:
            head.append(f"{self.forms[0].label} − {self.forms[1].label}")
        body = []
        for resolution, ratio in keys:
            label = f"{resolution:g}" + (f", λ_μ = {ratio:g}" if ratio != 100.0 else "")
            cells = [label, f"{exact:.6g}"]
            for rows in tables:
                row = rows.get((resolution, ratio))
                cells.append("not run" if row is None else
                             f"{float(row['settling_speed']):.6g} ({_pct(float(row['stokes_difference']), 2)})")
            if self.gap:
                a, b = (rows.get((resolution, ratio)) for rows in tables[:2])
                cells.append("" if a is None or b is None else
                             f"{100.0 * (float(a['stokes_difference']) - float(b['stokes_difference'])):.2f} %")
            body.append(cells)
        source = "the exact Stokes speed of the box, `isphcli/creeping_flow.py` (`confined_translation_drag`)"
        return "\n".join(_table(head, body) + ["", _files_note(self.files, source)])


@dataclass(frozen=True)
class SedXiaBlock:
    """SED against Xia et al. (2009): per resolution (the first case that holds it) the terminal settling speed in
    cm/s, the overshoot past broadside, the largest sideways drift and its height, each against
    ``XIA2009_SED_EVENTS`` (checked against the copies the report wrote into a file), the final angle and, where the
    file has them, the largest deviations from the digitised path and angle curves."""
    cases: tuple[Case, ...]

    @property
    def files(self) -> tuple[str, ...]:
        return tuple(c.path for c in self.cases)

    def render(self, root: Path) -> str:
        from .comparisons.sed import XIA_LABEL, reference_units
        from .published import XIA2009_SED_EVENTS as XIA

        velocity = reference_units()[0]
        needed = ("resolution", "terminal_speed", "angle_overshoot_deg", "max_drift_over_a", "y_at_max_drift_over_a",
                  "angle_from_broadside_deg")
        refs = {"ref_terminal_speed_cm_s": "terminal_speed_cm_s", "ref_angle_overshoot_deg": "angle_overshoot_deg",
                "ref_max_drift_over_a": "max_drift_over_a", "ref_y_at_max_drift_over_a": "y_at_max_drift_over_a"}
        head = ["A/Δx", "terminal −v (cm/s)", "difference", "overshoot past broadside", "largest drift (A)",
                "at y/A", "final angle", "path: largest deviation", "angle: largest deviation"]
        body = [[XIA_LABEL, _fixed(XIA["terminal_speed_cm_s"], 4), "", f"{XIA['angle_overshoot_deg']:.2f}°",
                 f"{XIA['max_drift_over_a']:.3f}", f"{XIA['y_at_max_drift_over_a']:.2f}", "", "", ""]]
        seen = set()
        for case in self.cases:
            for row in _rows_of(root, case, needed):
                resolution = float(row["resolution"])
                if resolution in seen:
                    continue
                seen.add(resolution)
                for column, key in refs.items():
                    if row.get(column, "").strip():
                        _agree(case.path, column, float(row[column]), XIA[key])
                speed = float(row["terminal_speed"]) * velocity
                over, drift = float(row["angle_overshoot_deg"]), float(row["max_drift_over_a"])
                path_dev, angle_dev = _number(row.get("path_max_deviation_over_a", "")), \
                    _number(row.get("angle_max_deviation_deg", ""))
                body.append([
                    f"{resolution:g}", _fixed(speed, 4),
                    _pct(speed / XIA["terminal_speed_cm_s"] - 1.0, 2),
                    f"{over:.1f}° ({_pct(over / XIA['angle_overshoot_deg'] - 1.0, 1)})",
                    f"{drift:.3f} ({_pct(drift / XIA['max_drift_over_a'] - 1.0, 1)})",
                    _fixed(float(row["y_at_max_drift_over_a"]), 2),
                    f"{float(row['angle_from_broadside_deg']):.2f}°",
                    "" if math.isnan(path_dev) else
                    f"{_signed(path_dev, 3)} A at y = {float(row['path_max_deviation_at_y_over_a']):g} A",
                    "" if math.isnan(angle_dev) else
                    f"{_signed(angle_dev, 1)}° at y = {float(row['angle_max_deviation_at_y_over_a']):g} A"])
        source = f"{XIA_LABEL}, `studies/published.py::XIA2009_SED_EVENTS`"
        return "\n".join(_table(head, body) + ["", _files_note(self.files, source)])


@dataclass(frozen=True)
class UhlmannBlock:
    """Uhlmann's two discs (DKT): a column per stored run (its two rows, trailing and leading), Uhlmann's value
    first (``UHLMANN2005_DKT_EVENTS`` and the end of his digitised curves, checked against the copies the report
    wrote into each file): kissing, smallest gap, tumbling, the peak fall speeds, the largest fall-distance
    differences and the positions at his last time, each with isph's difference from his."""
    cases: tuple[Case, ...]

    @property
    def files(self) -> tuple[str, ...]:
        return tuple(c.path for c in self.cases)

    def render(self, root: Path) -> str:
        import numpy as np

        from .comparisons.ddd import time_unit_s
        from .published import KOBLITZ2017_DKT_LEADING, UHLMANN2005_DKT
        from .published import UHLMANN2005_DKT_EVENTS as EV

        needed = ("role", "t_last", "kissing_time_s", "kissing_gap", "tumbling_time_s", "peak_settling_speed_cm_s",
                  "peak_time_s", "fall_max_deviation_drafting", "fall_max_deviation_koblitz", "fall_final_cm",
                  "lateral_final_cm")
        runs = []
        for case in self.cases:
            by_role = {}
            for row in _rows_of(root, case, needed):
                role = row["role"]
                for column, ref in (("ref_kissing_time_s", EV["kissing_time_s"]),
                                    ("ref_tumbling_time_s", EV["tumbling_time_s"]),
                                    ("ref_peak_settling_speed_cm_s", EV["peak_fall_speed_cm_s"][role]),
                                    ("ref_peak_time_s", EV["peak_time_s"][role]),
                                    ("ref_fall_final_cm", UHLMANN2005_DKT[role][-1][1]),
                                    ("ref_lateral_final_cm", UHLMANN2005_DKT[role][-1][2])):
                    _agree(case.path, f"{column} ({role})", float(row[column]), ref)
                by_role[role] = row
            if set(by_role) != {"trailing", "leading"}:
                raise PageError(f"{case.path}: {dict(case.match)} has not one trailing and one leading disc")
            runs.append(by_role)
        unit = time_unit_s(EV["length_cm"], EV["gravity_cm_s2"])
        lead, kob = np.array(UHLMANN2005_DKT["leading"]), np.array(KOBLITZ2017_DKT_LEADING)
        gap = (np.interp(kob[:, 0], lead[:, 0], lead[:, 1]) - kob[:, 1]) / EV["length_cm"]
        uhlmann_koblitz = float(gap[int(np.argmax(np.abs(gap)))])
        t_end = UHLMANN2005_DKT["trailing"][-1][0]

        def cell(fn):
            return [fn(r["trailing"], r["leading"]) for r in runs]

        def kissing(t, _):
            k = float(t["kissing_time_s"])
            return f"{k:.3f} ({_signed(k - EV['kissing_time_s'], 3)})"

        def tumbling(t, _):
            k = _number(t["tumbling_time_s"])
            if math.isnan(k):
                return f"none by {float(t['t_last']) * unit:.2f}"
            return f"{k:.3f} ({_signed(k - EV['tumbling_time_s'], 3)})"

        def peak(role):
            def fn(t, lead_row):
                row = t if role == "trailing" else lead_row
                v = float(row["peak_settling_speed_cm_s"])
                return (f"{v:.1f} ({float(row['peak_time_s']):.3f}), "
                        f"{_pct(v / EV['peak_fall_speed_cm_s'][role] - 1.0, 1)}")
            return fn

        def pair(column, digits, ref_index=None):
            def fn(t, lead_row):
                a, b = float(t[column]), float(lead_row[column])
                text = f"{_signed(a, digits)} / {_signed(b, digits)}" if ref_index is None else \
                    f"{_fixed(a, digits)} / {_fixed(b, digits)}"
                if ref_index is not None:
                    ra = UHLMANN2005_DKT["trailing"][-1][ref_index]
                    rb = UHLMANN2005_DKT["leading"][-1][ref_index]
                    text += f" ({_signed(a - ra, digits)} / {_signed(b - rb, digits)})"
                return text
            return fn

        def ref_pair(index):
            return " / ".join(_fixed(UHLMANN2005_DKT[r][-1][index], 3) for r in ("trailing", "leading"))

        head = ["", "Uhlmann 2005"] + [c.label for c in self.cases]
        body = [
            ["kissing: time of the smallest gap before tumbling (s)", f"≈ {EV['kissing_time_s']:.2f}"]
            + cell(kissing),
            ["smallest gap (d)", ""] + cell(lambda t, _: _fixed(float(t["kissing_gap"]), 3)),
            ["tumbling: the fall order inverts (s)", f"{EV['tumbling_time_s']:.3f}"] + cell(tumbling),
            ["peak fall speed, trailing (cm/s, at s)",
             f"{EV['peak_fall_speed_cm_s']['trailing']:.1f} ({EV['peak_time_s']['trailing']:.3f})"]
            + cell(peak("trailing")),
            ["peak fall speed, leading (cm/s, at s)",
             f"{EV['peak_fall_speed_cm_s']['leading']:.1f} ({EV['peak_time_s']['leading']:.3f})"]
            + cell(peak("leading")),
            [f"largest fall-distance difference up to {EV['kissing_time_s']:g} s, trailing / leading (d)", ""]
            + cell(pair("fall_max_deviation_drafting", 2)),
            [f"largest fall-distance difference from Koblitz et al. 2017, leading, to {kob[-1, 0]:g} s (d)",
             f"Uhlmann: {_signed(uhlmann_koblitz, 2)}"]
            + cell(lambda _, lead_row: _signed(float(lead_row["fall_max_deviation_koblitz"]), 2)),
            [f"fall distance at {t_end:g} s, trailing / leading (cm)", ref_pair(1)]
            + cell(pair("fall_final_cm", 3, 1)),
            [f"lateral offset at {t_end:g} s, trailing / leading (cm)", ref_pair(2)]
            + cell(pair("lateral_final_cm", 3, 2)),
        ]
        source = ("Uhlmann 2005 and Koblitz et al. 2017 as digitised, `studies/published.py::UHLMANN2005_DKT`, "
                  "`UHLMANN2005_DKT_EVENTS`, `KOBLITZ2017_DKT_LEADING`")
        return "\n".join(_table(head, body) + ["", _files_note(self.files, source, " In brackets: isph − Uhlmann.")])


_CREEPING = "studies/results/sdd_creeping.csv"
_UHLMANN = "studies/results/dkt_uhlmann_resolution.csv"

# the page's generated tables: name -> how it is made
BLOCKS = {
    "table1_d18_implicit": Table1Block((Run("isph", "studies/results/table1_d18_implicit.csv"),)),
    "table1_d10_explicit": Table1Block((Run("isph", "studies/results/table1_d10_explicit.csv"),)),
    "table1_d10_implicit": Table1Block((Run("isph", "studies/results/table1_d10_implicit.csv"),)),
    "table1_d18_stress": Table1Block((Run("before", "studies/results/table1_d18_implicit.csv"),
                                      Run("after", "studies/results/table1_d18_implicit_stress.csv")),
                                     percent_digits=2),
    "table1_d18_stress_6375c7e": Table1Block((Run("stored sweep", "studies/results/table1_d18_implicit_stress.csv"),
                                              Run("6375c7e", "studies/results/table1_d18_implicit_stress_6375c7e.csv")),
                                             percent_digits=2, speed_sign=-1, pass_time=True),
    "table1_d18_body_relative": Table1Block((Run("stress", "studies/results/table1_d18_implicit_stress_6375c7e.csv"),
                                             Run("body-relative", "studies/results/table1_d18_body_relative.csv")),
                                            percent_digits=2, speed_sign=-1, passing=False),
    "sdd_resolution": Table1SeriesBlock((Case("", "studies/results/resolution_implicit.csv"),), "resolution", "D/Δx"),
    "sdd_body_mass": Table1SeriesBlock((Case("paper's masses", "studies/results/resolution_implicit.csv"),
                                        Case("geometric mass", "studies/results/resolution_geometric_implicit.csv")),
                                       "resolution", "D/Δx", only=(8, 10, 12, 14, 18, 24)),
    "sdd_shifting": Table1SeriesBlock((Case("", "studies/results/shifting_d10_implicit.csv"),), "shifting", "ε",
                                      names=(("0.04", "0.04 (default)"),)),
    "sdr_d8": SdrBlock(Case("", "studies/results/sdr_d8.csv")),
    "sdd_creeping": CreepingBlock((Case("stress form", _CREEPING, (("viscous_form", "stress"),)),
                                   Case("Laplacian form", _CREEPING, (("viscous_form", "laplacian"),))), gap=True),
    "sdd_creeping_body_relative": CreepingBlock((
        Case("stress form", _CREEPING, (("viscous_form", "stress"), ("viscosity_ratio", "100"))),
        Case("Laplacian form", _CREEPING, (("viscous_form", "laplacian"), ("viscosity_ratio", "100"))),
        Case("body-relative form", "studies/results/sdd_creeping_body_relative.csv"))),
    "sed_xia": SedXiaBlock((Case("", "studies/results/sed_xia.csv"),
                            Case("", "studies/results/sed_resolution_geometric.csv", (("angle", "45"),)))),
    "dkt_uhlmann_resolution": UhlmannBlock(tuple(Case(f"D/Δx = {n}", _UHLMANN, (("case", f"uhl_d{n}"),))
                                                 for n in (8, 12, 16))),
    "dkt_uhlmann_body_relative": UhlmannBlock((
        Case("stress form", _UHLMANN, (("case", "uhl_d16"),)),
        Case("body-relative form", "studies/results/dkt_uhlmann_d16_body_relative.csv"))),
}


def _key(scheme: str, ratio: float) -> tuple[str, float]:
    return str(scheme), float(ratio)


def _number(text: str) -> float:
    return float(text) if text.strip() else math.nan


def _read_rows(path: Path) -> dict[tuple[str, float], dict[str, float]]:
    """The report table's rows by (scheme, viscosity ratio), the numeric columns as floats (NaN where empty)."""
    try:
        with path.open(newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as exc:
        raise PageError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    needed = ("scheme", "viscosity_ratio", "y_c", "v_c", "paper_y_c", "paper_v_c", "rel_diff_v_c", "t_pass",
              "rel_diff_v_c_at_pass")
    out = {}
    for row in rows:
        missing = [c for c in needed if c not in row]
        if missing:
            raise PageError(f"{path}: no column {', '.join(missing)} (a Table-1 report table is needed)")
        values = {c: _number(row[c]) for c in needed if c != "scheme"}
        key = _key(row["scheme"], values["viscosity_ratio"])
        if key in out:
            raise PageError(f"{path}: two rows for {row['scheme']} {row['viscosity_ratio']}")
        out[key] = values
    return out


def _check_paper(run: Run, row: dict[str, float], paper) -> None:
    if (row["paper_y_c"], row["paper_v_c"]) != (paper.y_c, paper.v_c):
        raise PageError(f"{run.path}: the paper's values of {paper.scheme} {paper.viscosity_ratio:g} are "
                        f"{row['paper_y_c']}, {row['paper_v_c']}, not Table 1's {paper.y_c}, {paper.v_c}")


def _minus(text: str) -> str:
    return text.replace("-", "−")


def _fixed(value: float, digits: int) -> str:
    return _minus(f"{value:.{digits}f}")


def _signed(value: float, digits: int) -> str:
    return _minus(f"{value:+.{digits}f}")


def blocks_of(text: str) -> list[tuple[str, int, int]]:
    """The page's generated blocks: (name, first line of the content, line of the end marker), 0-based."""
    lines = text.split("\n")
    found, open_at = [], None
    for i, line in enumerate(lines):
        begin = BEGIN.match(line.strip())
        if begin:
            if open_at is not None:
                raise PageError(f"line {i + 1}: a block begins inside block {open_at[0]!r}")
            open_at = (begin["name"], i + 1)
        elif line.strip() == END:
            if open_at is None:
                raise PageError(f"line {i + 1}: {END} without a block")
            found.append((open_at[0], open_at[1], i))
            open_at = None
    if open_at is not None:
        raise PageError(f"block {open_at[0]!r} (line {open_at[1]}) has no {END}")
    names = [name for name, _, _ in found]
    unknown = sorted(set(names) - set(BLOCKS))
    if unknown:
        raise PageError(f"unknown generated block(s) {', '.join(unknown)}; known: {', '.join(BLOCKS)}")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise PageError(f"generated block(s) {', '.join(twice)} appear more than once")
    return found


def regenerate(text: str, root: Path) -> tuple[str, list[str]]:
    """The page with every generated block rendered afresh from its stored files, and the names that changed."""
    lines = text.split("\n")
    changed = []
    for name, start, end in reversed(blocks_of(text)):
        fresh = BLOCKS[name].render(root).split("\n")
        if lines[start:end] != fresh:
            changed.append(name)
            lines[start:end] = fresh
    return "\n".join(lines), sorted(changed)


def missing_blocks(text: str) -> list[str]:
    """The known blocks the page does not hold."""
    present = {name for name, _, _ in blocks_of(text)}
    return [name for name in BLOCKS if name not in present]


def update_page(page: Path, root: Path, *, check: bool = False) -> list[str]:
    """Rewrite (or with ``check`` only compare) the page's generated blocks; the names of those that differed."""
    try:
        text = page.read_text(encoding="utf-8")
    except OSError as exc:
        raise PageError(f"{page}: cannot be read ({exc.strerror or exc})") from None
    fresh, changed = regenerate(text, root)
    if changed and not check:
        page.write_text(fresh, encoding="utf-8")
    return changed


__all__ = ["BLOCKS", "COMMAND", "Case", "CreepingBlock", "PageError", "Run", "SdrBlock", "SedXiaBlock", "Table1Block",
           "Table1SeriesBlock", "UhlmannBlock", "blocks_of", "missing_blocks", "regenerate",
           "update_page"]
