"""Reading case and study files, applying ``--set`` overrides, and turning every problem into a ``ConfigError``.

A user who mistypes a key or a value gets one message naming the file (with the line, where the YAML has
one), the key path and what is allowed, never a traceback. Overrides are applied to the raw YAML mapping
before validation, so a value from ``--set`` is checked by exactly the same rules as one from the file.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import re
import types
import typing
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any, Literal, Union

import yaml
from pydantic import BaseModel, ValidationError

from .models import CaseConfig, StudyConfig

# ---------------------------------------------------------------------------------------------- errors


class ConfigError(Exception):
    """A problem with user input: which file, which key, what is wrong and what would be allowed.

    ``str()`` gives one line (``FILE[:LINE]: KEY: MESSAGE``), plus an indented second line with the
    allowed values, the bound or the closest valid key when there is one.
    """

    def __init__(self, file: str | Path | None, key: str, message: str, *, line: int | None = None,
                 hint: str | None = None):
        self.file = str(file) if file is not None else None
        self.key = key
        self.message = message
        self.line = line
        self.hint = hint
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.file or "<input>"
        if self.line is not None:
            where += f":{self.line}"
        # A message from a check across sections already starts with the key it is about.
        if self.key and not self.message.startswith(self.key):
            head = f"{where}: {self.key}: {self.message}"
        else:
            head = f"{where}: {self.message}"
        return head if not self.hint else f"{head}\n  {self.hint}"


# ----------------------------------------------------------------------------------- the key space


def strip_optional(annotation):
    """``X | None`` -> ``X``; anything else unchanged."""
    if typing.get_origin(annotation) in (Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1:
            return args[0]
    return annotation


def is_model(annotation) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, BaseModel)


def _field_keys(model: type[BaseModel]) -> list[str]:
    return list(model.model_fields)


def describe_allowed(annotation) -> str | None:
    """Allowed values of an enum or literal annotation, as 'a, b, c'; None for other types."""
    annotation = strip_optional(annotation)
    if isinstance(annotation, type) and issubclass(annotation, Enum):
        return ", ".join(str(m.value) for m in annotation)
    if typing.get_origin(annotation) is Literal:
        return ", ".join(str(a) for a in typing.get_args(annotation))
    return None


def _annotation_at(root: type[BaseModel], loc: tuple) -> Any:
    """The annotation reached by following ``loc`` from ``root``; None when the path leaves the schema."""
    annotation: Any = root
    for part in loc:
        annotation = strip_optional(annotation)
        if is_model(annotation):
            field = annotation.model_fields.get(str(part))
            if field is None:
                return None
            annotation = field.annotation
        elif typing.get_origin(annotation) in (list, tuple, dict):
            args = typing.get_args(annotation)
            annotation = args[-1] if args else Any
        else:
            return None
    return annotation


def all_keys(model: type[BaseModel] = CaseConfig, prefix: str = "") -> list[str]:
    """Every dotted key of the model, list items shown at index 0 (``bodies.0.center``)."""
    keys = []
    for name, field in model.model_fields.items():
        key = f"{prefix}{name}"
        annotation = strip_optional(field.annotation)
        if is_model(annotation):
            keys += all_keys(annotation, key + ".")
        elif typing.get_origin(annotation) is list and is_model(typing.get_args(annotation)[0]):
            keys.append(key)
            keys += all_keys(typing.get_args(annotation)[0], key + ".0.")
        else:
            keys.append(key)
    return keys


def _suggest_key(root: type[BaseModel], loc: tuple) -> str | None:
    """The valid key the user most probably meant by the unknown last part of ``loc``.

    First a close match among the siblings (``numerics.viscosity_ratoi`` -> ``numerics.viscosity_ratio``);
    failing that a key elsewhere with the same or a close last part (``viscosity_ratio`` -> ``numerics.…``).
    """
    *parents, unknown = [str(p) for p in loc]
    owner = strip_optional(_annotation_at(root, tuple(parents)))
    if is_model(owner):
        near = difflib.get_close_matches(unknown, _field_keys(owner), n=1, cutoff=0.6)
        if near:
            return ".".join([*parents, near[0]])
    keys = all_keys(root)
    leaves = {k.rsplit(".", 1)[-1]: k for k in keys}
    near = difflib.get_close_matches(unknown, list(leaves), n=1, cutoff=0.75)
    if near:
        return leaves[near[0]]
    near = difflib.get_close_matches(".".join(str(p) for p in loc), keys, n=1, cutoff=0.6)
    return near[0] if near else None


def _unknown_key_error(file, root, loc: tuple, line=None, source="") -> ConfigError:
    key = ".".join(str(p) for p in loc)
    suggestion = _suggest_key(root, loc)
    owner = strip_optional(_annotation_at(root, tuple(loc[:-1])))
    if suggestion:
        hint = f"did you mean '{suggestion}'?"
    elif is_model(owner):
        where = ".".join(str(p) for p in loc[:-1]) or "the top level"
        hint = f"valid keys of {where}: {', '.join(_field_keys(owner))}"
    else:
        hint = None
    return ConfigError(file, key, f"unknown key{source}", line=line, hint=hint)


# -------------------------------------------------------------------------------------- YAML reading


def _yaml_lines(text: str) -> dict[tuple, int]:
    """Line number (1-based) of every key path in a YAML text, for error messages."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return {}
    lines: dict[tuple, int] = {}

    def visit(node, path):
        if isinstance(node, yaml.MappingNode):
            for key_node, value_node in node.value:
                p = path + (key_node.value,)
                lines[p] = key_node.start_mark.line + 1
                visit(value_node, p)
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                p = path + (i,)
                lines[p] = item.start_mark.line + 1
                visit(item, p)

    if root is not None:
        visit(root, ())
    return lines


@dataclass
class _YamlDocument:
    path: Path
    data: dict
    lines: dict[tuple, int]

    def line_of(self, loc: tuple) -> int | None:
        loc = tuple(int(p) if isinstance(p, str) and p.isdigit() else p for p in loc)
        for n in range(len(loc), 0, -1):
            if loc[:n] in self.lines:
                return self.lines[loc[:n]]
        return None


def _read_yaml(path: str | Path) -> _YamlDocument:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(path, "", "no such file") from None
    except IsADirectoryError:
        raise ConfigError(path, "", "is a directory, not a config file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(path, "", f"cannot be read: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        line = mark.line + 1 if mark is not None else None
        raise ConfigError(path, "", f"YAML syntax error: {problem}", line=line,
                          hint=f"line {line}, column {mark.column + 1}" if mark is not None else None) from None
    if data is None:
        raise ConfigError(path, "", "the file is empty")
    if not isinstance(data, dict):
        raise ConfigError(path, "", f"the top level must be a mapping of keys, not a {type(data).__name__}")
    return _YamlDocument(path, data, _yaml_lines(text))


# ------------------------------------------------------------------------------------------ overrides


def parse_set_options(options: list[str] | tuple[str, ...] | None) -> dict[str, Any]:
    """``["numerics.scheme=WAM", "time.end=0.05"]`` -> ``{"numerics.scheme": "WAM", "time.end": 0.05}``.

    The value is YAML, so numbers, booleans, lists (``[4, 16]``) and ``null`` come out typed.
    """
    overrides: dict[str, Any] = {}
    for option in options or ():
        key, sep, text = option.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError("--set", option, "expected KEY=VALUE",
                              hint="for example --set numerics.viscosity_ratio=100")
        try:
            overrides[key] = yaml.safe_load(text) if text.strip() else None
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or str(exc)
            raise ConfigError("--set", key, f"the value {text!r} is not valid YAML: {problem}") from None
    return overrides


def apply_overrides(data: dict, overrides: dict[str, Any], *, file=None, root: type[BaseModel] = CaseConfig,
                    source: str = " (from --set)") -> dict:
    """Return a copy of the raw mapping ``data`` with each dotted key set to its value.

    Keys are checked against the model's key space first, so an unknown key fails here with the closest
    valid one; values are left for the model to check. List items are addressed by index
    (``bodies.0.center``); missing sections are created.
    """
    data = _deep_copy(data)
    for key, value in overrides.items():
        parts = str(key).split(".")
        if any(not p for p in parts):
            raise ConfigError(file, key, f"malformed key{source}", hint="keys are dotted paths like numerics.scheme")
        node: Any = data
        annotation: Any = root
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            annotation = strip_optional(annotation)
            loc = tuple(parts[: depth + 1])
            if is_model(annotation):
                if part not in annotation.model_fields:
                    raise _unknown_key_error(file, root, loc, source=source)
                annotation = annotation.model_fields[part].annotation
                if not isinstance(node, dict):
                    raise ConfigError(file, ".".join(parts[:depth]), f"is not a section{source}")
                if last:
                    node[part] = value
                else:
                    if node.get(part) is None:
                        node[part] = {} if is_model(strip_optional(annotation)) else None
                    if node[part] is None:
                        raise ConfigError(file, ".".join(loc), f"is not set, so it has no item {parts[depth + 1]!r}"
                                          f"{source}")
                    node = node[part]
            elif typing.get_origin(annotation) in (list, tuple):
                owner = ".".join(parts[:depth])
                if not part.isdigit():
                    raise ConfigError(file, ".".join(loc), f"{owner} is a list; address its items by index{source}",
                                      hint=f"for example {owner}.0")
                index = int(part)
                if not isinstance(node, list) or index >= len(node):
                    size = len(node) if isinstance(node, list) else 0
                    allowed = f"indices 0 to {size - 1}" if size else "no items"
                    raise ConfigError(file, ".".join(loc), f"no such item{source}; {owner} has {allowed}")
                args = typing.get_args(annotation)
                annotation = args[0] if typing.get_origin(annotation) is list else args[min(index, len(args) - 1)]
                if last:
                    node[index] = value
                else:
                    node = node[index]
            elif typing.get_origin(annotation) is dict:
                annotation = typing.get_args(annotation)[-1]
                if last:
                    node[part] = value
                else:
                    node = node.setdefault(part, {})
            else:
                raise ConfigError(file, ".".join(parts[:depth]), f"is a single value and has no key {part!r}{source}")
    return data


def _deep_copy(value):
    """Copy of nested dicts and lists (tuples become lists, so their items can be overridden)."""
    if isinstance(value, dict):
        return {k: _deep_copy(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_deep_copy(v) for v in value]
    return value


# ---------------------------------------------------------------------------------------- validation

_BOUND_WORDS = {"gt": ">", "ge": "≥", "lt": "<", "le": "≤"}
_SECTION_KEY = re.compile(r"\b(?:case|title|physics|domain|bodies|numerics|time|output)(?:\.\w+)*")


def _format_input(value) -> str:
    if isinstance(value, (dict, list)) and len(repr(value)) > 60:
        return type(value).__name__
    return repr(value)


def _error_from_pydantic(err: dict, *, file, root: type[BaseModel], doc: _YamlDocument | None,
                         overridden: set[str], source: str, others: int) -> ConfigError:
    loc = tuple(err["loc"])
    kind = err["type"]
    ctx = err.get("ctx") or {}
    key = ".".join(str(p) for p in loc)
    annotation = _annotation_at(root, loc)
    from_override = key in overridden or any(key.startswith(k + ".") for k in overridden)
    source = source if from_override else ""
    line = doc.line_of(loc) if (doc and not from_override) else None
    value = _format_input(err.get("input"))
    hint = None

    if kind == "extra_forbidden":
        e = _unknown_key_error(file, root, loc, line=line, source=source)
        if others:
            e.hint = (e.hint + "; " if e.hint else "") + f"{others} more problem(s) after this one"
        return e
    if kind in ("enum", "literal_error"):
        allowed = describe_allowed(annotation) or ctx.get("expected", "")
        message, hint = f"{value} is not an allowed value{source}", f"allowed values: {allowed}"
    elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        bound = next((f"{_BOUND_WORDS[b]} {ctx[b]:g}" for b in ("gt", "ge", "lt", "le") if b in ctx), "")
        message, hint = f"{value} is out of range{source}", f"must be {bound}"
        field = _field_info_at(root, loc)
        if field is not None:
            rng = range_text(field)
            if rng:
                hint = f"must be {rng}"
    elif kind == "missing":
        allowed = describe_allowed(annotation)
        message = "required key is missing"
        hint = f"allowed values: {allowed}" if allowed else None
    elif kind in ("float_parsing", "float_type", "int_parsing", "int_type", "int_from_float"):
        wanted = "a whole number" if kind.startswith("int") else "a number"
        message, hint = f"{value} is not {wanted}{source}", f"expected {wanted}"
    elif kind in ("bool_parsing", "bool_type"):
        message, hint = f"{value} is not a boolean{source}", "expected true or false"
    elif kind in ("tuple_type", "too_short", "too_long") and typing.get_origin(strip_optional(annotation)) is tuple:
        n = len(typing.get_args(strip_optional(annotation)))
        message, hint = f"{value} is not a pair of numbers{source}", f"expected a list of {n} numbers, e.g. [1.0, 2.0]"
    elif kind in ("model_type", "model_attributes_type", "dict_type"):
        message = f"{value} is not a section{source}"
        sub = strip_optional(annotation)
        hint = f"expected a mapping with keys: {', '.join(_field_keys(sub))}" if is_model(sub) else "expected a mapping"
    elif kind == "value_error":
        message = str(ctx.get("error", err["msg"])).removeprefix("Value error, ")
        if not loc:
            # A check across several sections (geometry): its message names the keys involved.
            match = _SECTION_KEY.search(message)
            key = match.group(0) if match else ""
            if match and doc:
                line = doc.line_of(tuple(key.split(".")))
    else:
        message = f"{err['msg']}{source}"
    if others:
        hint = (hint + "; " if hint else "") + f"{others} more problem(s) after this one"
    return ConfigError(file, key, message, line=line, hint=hint)


def _field_info_at(root: type[BaseModel], loc: tuple):
    if not loc:
        return None
    owner = strip_optional(_annotation_at(root, loc[:-1]))
    if is_model(owner):
        return owner.model_fields.get(str(loc[-1]))
    return None


def bounds_of(field) -> dict[str, float]:
    """Numeric bounds of a pydantic field: ``{"gt": 0, "le": 1}`` and so on."""
    out = {}
    for meta in field.metadata:
        for name in ("gt", "ge", "lt", "le"):
            v = getattr(meta, name, None)
            if v is not None:
                out[name] = v
    return out


def range_text(field, joiner: str = " and ") -> str:
    """The field's bounds as text: '≥ 0.8 and ≤ 2'; empty when it has none."""
    b = bounds_of(field)
    return joiner.join(f"{_BOUND_WORDS[name]} {b[name]:g}" for name in ("gt", "ge", "lt", "le") if name in b)


def _validate(model: type[BaseModel], data: dict, *, file, doc, overridden=frozenset(), source=""):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        raise _error_from_pydantic(errors[0], file=file, root=model, doc=doc, overridden=set(overridden),
                                   source=source, others=len(errors) - 1) from None


def _fill_empty_sections(data: dict, model: type[BaseModel]) -> dict:
    """A section left empty in YAML (``numerics:`` with every line commented out) means its defaults."""
    out = dict(data)
    for name, field in model.model_fields.items():
        if name in out and out[name] is None and is_model(strip_optional(field.annotation)):
            out[name] = {}
    return out


# ------------------------------------------------------------------------------------------- cases


def is_study_file(data: dict) -> bool:
    return "base" in data and "case" not in data


def load_case(path: str | Path, overrides: dict[str, Any] | None = None) -> CaseConfig:
    """Read a case config, apply dotted overrides (from ``--set``), validate; ``ConfigError`` on any problem."""
    doc = _read_yaml(path)
    if is_study_file(doc.data):
        raise ConfigError(path, "base", "this is a study file, not a case config",
                          hint="isph run takes a case config (it starts with `case:`); `isph validate` checks and expands a study")
    return config_from_mapping(doc.data, overrides or {}, file=path, doc=doc)


def config_from_mapping(data: dict, overrides: dict[str, Any], *, file, doc=None,
                        source: str = " (from --set)") -> CaseConfig:
    data = apply_overrides(_fill_empty_sections(data, CaseConfig), overrides, file=file, source=source)
    return _validate(CaseConfig, data, file=file, doc=doc, overridden=set(overrides), source=source)


def resolved_yaml(config: BaseModel) -> str:
    """The config with every default filled in, as YAML in the models' field order (stable, hashable)."""
    return yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False, allow_unicode=True,
                          default_flow_style=None, width=100)


def config_hash(config: BaseModel) -> str:
    return hashlib.sha256(resolved_yaml(config).encode("utf-8")).hexdigest()


def read_resolved(text: str) -> CaseConfig | None:
    """A resolved config stored by a run file or a checkpoint, read by this version: the keys added since
    it was written take their defaults (which keep the earlier behaviour). None if this version cannot read
    it (a key it no longer knows, a value it no longer allows)."""
    try:
        data = yaml.safe_load(text)
        return CaseConfig.model_validate(data) if isinstance(data, dict) else None
    except (yaml.YAMLError, ValidationError):
        return None


# ------------------------------------------------------------------------------------------- studies


@dataclass
class StudyCase:
    case_id: str  # from its varied parameters, filesystem-safe: "scheme=WHM,viscosity_ratio=100"
    overrides: dict[str, Any]  # every dotted key set on top of the base config (study `set` included)
    config: CaseConfig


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
        return keys


_UNSAFE = re.compile(r"[^A-Za-z0-9._=,+-]+")


def _value_text(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}" if float(f"{value:g}") == value else repr(value)
    if isinstance(value, (list, tuple)):
        return "_".join(_value_text(v) for v in value)
    return str(value)


def _short_names(keys: list[str]) -> dict[str, str]:
    """Last part of each dotted key, or the whole key where two keys share a last part."""
    leaf = {k: k.rsplit(".", 1)[-1] for k in keys}
    clash = {v for v in leaf.values() if list(leaf.values()).count(v) > 1}
    return {k: (k if leaf[k] in clash else leaf[k]) for k in keys}


def case_id_for(varied: dict[str, Any], names: dict[str, str]) -> str:
    if not varied:
        return "base"
    text = ",".join(f"{names.get(k, k)}={_value_text(v)}" for k, v in varied.items())
    return _UNSAFE.sub("_", text)


def load_study(path: str | Path, overrides: dict[str, Any] | None = None) -> Study:
    """Read a study file and expand it into cases: the cartesian product of ``vary``, then ``cases``.

    Each case's overrides are the study's ``set``, then its own varied values, then ``overrides`` (from
    the command line). Every case is validated; an error names the study file and the case.
    """
    doc = _read_yaml(path)
    path = Path(path)
    if not is_study_file(doc.data):
        raise ConfigError(path, "base", "required key is missing: this is not a study file",
                          hint="a study file names `base:` (a case config) and `vary:`; a case config starts with `case:`")
    study = _validate(StudyConfig, doc.data, file=path, doc=doc)
    base_path = (path.parent / study.base).resolve() if not Path(study.base).is_absolute() else Path(study.base)
    try:
        base = _read_yaml(base_path)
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

    combos: list[tuple[tuple, dict]] = []
    keys = list(study.vary)
    for values in itertools.product(*(study.vary[k] for k in keys)):
        combos.append((("vary",), dict(zip(keys, values))))
    for i, extra in enumerate(study.cases):
        combos.append((("cases", i), dict(extra)))
    if not combos:
        combos.append((("base",), {}))

    names = _short_names(list(dict.fromkeys(k for _, varied in combos for k in varied)))
    cases: list[StudyCase] = []
    seen: dict[str, tuple] = {}
    for where, varied in combos:
        case_id = case_id_for(varied, names)
        label = " → ".join(str(p) for p in where)
        if case_id in seen:
            raise ConfigError(path, label, f"case {case_id!r} appears twice", line=doc.line_of(where),
                              hint="each combination of varied values must be unique")
        seen[case_id] = where
        case_overrides = {**study.set, **varied, **(overrides or {})}
        try:
            config = config_from_mapping(base.data, case_overrides, file=path, source="")
        except ConfigError as exc:
            raise ConfigError(path, f"case {case_id} → {exc.key}", exc.message, line=doc.line_of(where),
                              hint=exc.hint) from None
        cases.append(StudyCase(case_id, case_overrides, config))
    return Study(path, study, base_path, cases)


def load_any(path: str | Path, overrides: dict[str, Any] | None = None) -> CaseConfig | Study:
    """A case config or a study, whichever the file is (a study file has ``base:`` and no ``case:``)."""
    doc = _read_yaml(path)
    if is_study_file(doc.data):
        return load_study(path, overrides)
    return config_from_mapping(doc.data, overrides or {}, file=path, doc=doc)
