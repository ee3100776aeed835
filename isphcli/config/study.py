"""Study files: a base case config and the parameters to vary, expanded into cases with ids.

Each case's overrides are the study's ``set``, then its own varied values, then those of the command
line. A case id is made of its varied values (``scheme=WHM,viscosity_ratio=100``) and is usable as a file
name. A ``sample:`` section adds points drawn from distributions (``sampling.py``): every grid point (the
``vary`` product and the ``cases``; the base alone when there are none) is run at every sample point, and
the sample point's part of the id is its index in the design (``scheme=WHM,sample=007``).
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .documents import is_study_file, read_yaml
from .errors import ConfigError, validate_model
from .models import CaseConfig, Distribution, StudyConfig
from .overrides import apply_overrides
from .sampling import design_points, sample_label
from .validation import config_from_mapping


@dataclass
class StudyCase:
    case_id: str  # from its varied parameters, filesystem-safe: "scheme=WHM,viscosity_ratio=100"
    overrides: dict[str, Any]  # every dotted key set on top of the base config (study `set` included)
    config: CaseConfig
    sample_index: int | None = None  # index of its point in the sample design


@dataclass
class Study:
    path: Path
    config: StudyConfig
    base_path: Path
    cases: list[StudyCase]

    @property
    def name(self) -> str:
        return self.config.name or self.path.stem

    @property
    def varied_keys(self) -> list[str]:
        keys = list(self.config.vary)
        for extra in self.config.cases:
            keys += [k for k in extra if k not in keys]
        return keys + self.sampled_keys

    @property
    def sampled_keys(self) -> list[str]:
        return list(self.config.sample.parameters) if self.config.sample is not None else []


# ------------------------------------------------------------------------------------ names and ids

_UNSAFE = re.compile(r"[^A-Za-z0-9._=,+-]+")


def _value_text(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}" if float(f"{value:g}") == value else repr(value)
    if isinstance(value, (list, tuple)):
        return "_".join(_value_text(v) for v in value)
    return str(value)


def short_names(keys: list[str], *, dot: str = ".") -> dict[str, str]:
    """Name of each varied dotted key: its last part, or the whole key (its dots as ``dot``) where two keys
    share a last part. Case ids keep the dots; the coordinates of ``study.nc`` use ``dot="__"``."""
    leaf = {k: k.rsplit(".", 1)[-1] for k in keys}
    values = list(leaf.values())
    return {k: (k.replace(".", dot) if values.count(leaf[k]) > 1 else leaf[k]) for k in keys}


def case_id_for(varied: dict[str, Any], names: dict[str, str]) -> str:
    """``scheme=WHM,viscosity_ratio=100`` from the varied values; ``base`` when nothing is varied."""
    if not varied:
        return "base"
    text = ",".join(f"{names.get(k, k)}={_value_text(v)}" for k, v in varied.items())
    return _UNSAFE.sub("_", text)


# --------------------------------------------------------------------------------------- expansion


def load_study(path: str | Path, overrides: dict[str, Any] | None = None) -> Study:
    """Read a study file and expand it into cases: the cartesian product of ``vary``, then ``cases``, each
    at every point of ``sample`` when the study has one.

    Each case's overrides are the study's ``set``, then its own varied values, then ``overrides`` (from
    the command line). Every case is validated; an error names the study file and the case.
    """
    doc = read_yaml(path)
    path = Path(path)
    if not is_study_file(doc.data):
        raise ConfigError(path, "base", "required key is missing: this is not a study file",
                          hint="a study file names `base:` (a case config) and `vary:`; "
                               "a case config starts with `case:`")
    study = validate_model(StudyConfig, doc.data, file=path, doc=doc)
    base_path = (path.parent / study.base).resolve() if not Path(study.base).is_absolute() else Path(study.base)
    try:
        base = read_yaml(base_path)
    except ConfigError as exc:
        raise ConfigError(path, "base", f"{study.base!r}: {exc.message}", line=doc.line_of(("base",)),
                          hint=str(exc)) from None
    if is_study_file(base.data):
        raise ConfigError(path, "base", f"{study.base!r} is a study file; base must be a case config",
                          line=doc.line_of(("base",)))
    config_from_mapping(base.data, {}, file=base_path, doc=base)  # the base must be valid on its own

    def check_keys(mapping: dict, section: tuple):
        # Every key must exist in the case config's key space before any case is built.
        for key in mapping:
            try:
                apply_overrides(base.data, {key: None}, file=path, source="")
            except ConfigError as exc:
                label = " → ".join(str(p) for p in section) + f" → {exc.key}"
                raise ConfigError(path, label, exc.message, line=doc.line_of(section + (key,)),
                                  hint=exc.hint) from None

    check_keys(study.set, ("set",))
    check_keys(study.vary, ("vary",))
    for i, extra in enumerate(study.cases):
        check_keys(extra, ("cases", i))
    for key, values in study.vary.items():
        if not values:
            raise ConfigError(path, f"vary → {key}", "the list of values is empty", line=doc.line_of(("vary", key)),
                              hint="give at least one value, or remove the key")

    sample = study.sample
    points: list[dict] = []
    if sample is not None:
        check_keys(sample.parameters, ("sample", "parameters"))
        _check_sampled_keys_are_free(path, doc, study, overrides or {})
        for key, parameter in sample.parameters.items():
            # the ends of a range are checked once here, so that an error names them, not a drawn point
            for end in ("low", "high"):
                value = getattr(parameter, end)
                if value is None:
                    continue
                try:
                    config_from_mapping(base.data, {**study.set, key: value}, file=path, source="")
                except ConfigError as exc:
                    if exc.key != key:
                        continue  # not about this key: the cases' own validation reports it
                    raise ConfigError(path, f"sample → parameters → {key} → {end}", exc.message,
                                      line=doc.line_of(("sample", "parameters", key, end)), hint=exc.hint) from None
        points = design_points(sample)

    combos: list[tuple[tuple, dict]] = []
    keys = list(study.vary)
    for values in itertools.product(*(study.vary[k] for k in keys)):
        combos.append((("vary",), dict(zip(keys, values))))
    for i, extra in enumerate(study.cases):
        combos.append((("cases", i), dict(extra)))
    if not combos:
        combos.append((("base",), {}))

    names = short_names(list(dict.fromkeys(k for _, varied in combos for k in varied)))
    expanded: list[tuple[tuple, str, dict, int | None]] = []
    for where, varied in combos:
        grid_id = case_id_for(varied, names)
        if not points:
            expanded.append((where, grid_id, varied, None))
            continue
        for i, point in enumerate(points):
            label = sample_label(i, len(points))
            case_id = f"{grid_id},{label}" if varied else label
            expanded.append((where, case_id, {**varied, **point}, i))
    cases: list[StudyCase] = []
    seen: dict[str, tuple] = {}
    for where, case_id, varied, index in expanded:
        label = " → ".join(str(p) for p in where)
        if case_id in seen:
            raise ConfigError(path, label, f"case {case_id!r} appears twice", line=doc.line_of(where),
                              hint="each combination of varied values must be unique")
        seen[case_id] = where
        if index is not None:
            where = ("sample",)
        case_overrides = {**study.set, **varied, **(overrides or {})}
        try:
            config = config_from_mapping(base.data, case_overrides, file=path, source="")
        except ConfigError as exc:
            hint = exc.hint
            drawn = sample.parameters.get(exc.key) if index is not None else None
            if drawn is not None and drawn.distribution is Distribution.normal:
                hint = (f"{hint}; " if hint else "") + "a normal distribution is unbounded: make `std` smaller"
            raise ConfigError(path, f"case {case_id} → {exc.key}", exc.message, line=doc.line_of(where),
                              hint=hint) from None
        cases.append(StudyCase(case_id, case_overrides, config, index))
    return Study(path, study, base_path, cases)


def _check_sampled_keys_are_free(path, doc, study: StudyConfig, overrides: dict) -> None:
    """A sampled key may not also be set, varied or given on the command line: one would hide the other."""
    for key in study.sample.parameters:
        if key in study.set:
            where = ("set", key)
        elif key in study.vary:
            where = ("vary", key)
        else:
            where = next((("cases", i) for i, extra in enumerate(study.cases) if key in extra), None)
        if where is not None:
            section = " → ".join(str(p) for p in where[:2])
            raise ConfigError(path, f"sample → parameters → {key}", f"is also given in {section}",
                              line=doc.line_of(("sample", "parameters", key)),
                              hint="a key is either sampled or set/varied; remove it from one of the two")
        if key in overrides:
            raise ConfigError("--set", key, f"is sampled by the study {path}",
                              hint="a sampled key cannot be overridden; edit the sample section instead")
