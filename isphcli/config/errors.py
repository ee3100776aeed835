"""``ConfigError``, and the translation of pydantic's validation errors into it.

A user who mistypes a key or a value gets one message naming the file (with the line, where the YAML has
one), the key path and what is allowed, never a traceback.
"""

from __future__ import annotations

import difflib
import re
import typing
from pathlib import Path

from pydantic import BaseModel, ValidationError

from .schema import (BOUND_WORDS, all_keys, annotation_at, describe_allowed, field_info_at, field_keys, is_model,
                     range_text, strip_optional)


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


# ------------------------------------------------------------------------------------- unknown keys


def suggest_key(root: type[BaseModel], loc: tuple) -> str | None:
    """The valid key the user most probably meant by the unknown last part of ``loc``.

    First a close match among the siblings (``numerics.viscosity_ratoi`` -> ``numerics.viscosity_ratio``);
    failing that a key elsewhere with the same or a close last part (``viscosity_ratio`` -> ``numerics.…``).
    """
    *parents, unknown = [str(p) for p in loc]
    owner = strip_optional(annotation_at(root, tuple(parents)))
    if is_model(owner):
        near = difflib.get_close_matches(unknown, field_keys(owner), n=1, cutoff=0.6)
        if near:
            return ".".join([*parents, near[0]])
    keys = all_keys(root)
    leaves = {k.rsplit(".", 1)[-1]: k for k in keys}
    near = difflib.get_close_matches(unknown, list(leaves), n=1, cutoff=0.75)
    if near:
        return leaves[near[0]]
    near = difflib.get_close_matches(".".join(str(p) for p in loc), keys, n=1, cutoff=0.6)
    return near[0] if near else None


def unknown_key_error(file, root, loc: tuple, line=None, source="") -> ConfigError:
    key = ".".join(str(p) for p in loc)
    suggestion = suggest_key(root, loc)
    owner = strip_optional(annotation_at(root, tuple(loc[:-1])))
    if suggestion:
        hint = f"did you mean '{suggestion}'?"
    elif is_model(owner):
        where = ".".join(str(p) for p in loc[:-1]) or "the top level"
        hint = f"valid keys of {where}: {', '.join(field_keys(owner))}"
    else:
        hint = None
    return ConfigError(file, key, f"unknown key{source}", line=line, hint=hint)


# ------------------------------------------------------------------------------ pydantic's errors

_SECTION_KEY = re.compile(r"\b(?:case|title|physics|domain|bodies|contact|initial_flow|numerics|time|output)(?:\.\w+)*")


def section_key_in(message: str) -> str:
    """The first dotted config key a message names (``bodies.0``, ``numerics.cfl``); empty if none."""
    match = _SECTION_KEY.search(message)
    return match.group(0) if match else ""


def _format_input(value) -> str:
    if isinstance(value, (dict, list)) and len(repr(value)) > 60:
        return type(value).__name__
    return repr(value)


def error_from_pydantic(err: dict, *, file, root: type[BaseModel], doc, overridden: set[str], source: str,
                        others: int) -> ConfigError:
    """One pydantic error as a ``ConfigError``; ``doc`` (a ``YamlDocument`` or None) gives the line."""
    loc = tuple(err["loc"])
    kind = err["type"]
    ctx = err.get("ctx") or {}
    key = ".".join(str(p) for p in loc)
    annotation = annotation_at(root, loc)
    from_override = key in overridden or any(key.startswith(k + ".") for k in overridden)
    source = source if from_override else ""
    line = doc.line_of(loc) if (doc and not from_override) else None
    value = _format_input(err.get("input"))
    hint = None

    if kind == "extra_forbidden":
        e = unknown_key_error(file, root, loc, line=line, source=source)
        if others:
            e.hint = (e.hint + "; " if e.hint else "") + f"{others} more problem(s) after this one"
        return e
    if kind in ("enum", "literal_error"):
        allowed = describe_allowed(annotation) or ctx.get("expected", "")
        message, hint = f"{value} is not an allowed value{source}", f"allowed values: {allowed}"
    elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        bound = next((f"{BOUND_WORDS[b]} {ctx[b]:g}" for b in ("gt", "ge", "lt", "le") if b in ctx), "")
        message, hint = f"{value} is out of range{source}", f"must be {bound}"
        field = field_info_at(root, loc)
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
        args = typing.get_args(strip_optional(annotation))
        if Ellipsis in args:  # a point or vector of the case's dimension
            message, hint = (f"{value} is not a list of numbers{source}",
                             "expected 2 numbers in 2-D, e.g. [1.0, 2.0], or 3 in 3-D (domain.depth set)")
        else:
            message, hint = (f"{value} is not a pair of numbers{source}",
                             f"expected a list of {len(args)} numbers, e.g. [1.0, 2.0]")
    elif kind == "too_short" and "min_length" in ctx:
        message = f"needs at least {ctx['min_length']} entr{'y' if ctx['min_length'] == 1 else 'ies'}{source}"
    elif kind in ("model_type", "model_attributes_type", "dict_type"):
        message = f"{value} is not a section{source}"
        sub = strip_optional(annotation)
        hint = f"expected a mapping with keys: {', '.join(field_keys(sub))}" if is_model(sub) else "expected a mapping"
    elif kind == "value_error":
        message = str(ctx.get("error", err["msg"])).removeprefix("Value error, ")
        if not loc:
            # A check across several sections (geometry): its message names the keys involved.
            key = section_key_in(message)
            if key and doc:
                line = doc.line_of(tuple(key.split(".")))
    else:
        message = f"{err['msg']}{source}"
    if others:
        hint = (hint + "; " if hint else "") + f"{others} more problem(s) after this one"
    return ConfigError(file, key, message, line=line, hint=hint)


def validate_model(model: type[BaseModel], data: dict, *, file, doc, overridden=frozenset(), source=""):
    """``model.model_validate(data)``, its first error (and the count of the others) as a ``ConfigError``."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        raise error_from_pydantic(errors[0], file=file, root=model, doc=doc, overridden=set(overridden),
                                  source=source, others=len(errors) - 1) from None
