"""The config reference (``docs/config.md``), generated from the models so that it cannot drift from them.

    python -m isphcli.config.docs_page > docs/config.md

A test compares the committed file with this output.
"""

from __future__ import annotations

import typing
from enum import Enum
from typing import Literal

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from .schema import describe_allowed, is_model, range_text, strip_optional
from .models import CaseConfig, Sample, SampledParameter, StudyConfig

def _type_text(annotation) -> str:
    optional = annotation is not strip_optional(annotation)
    annotation = strip_optional(annotation)
    origin = typing.get_origin(annotation)
    if isinstance(annotation, type) and issubclass(annotation, Enum) or origin is Literal:
        text = "one of: " + ", ".join(f"`{v.strip()}`" for v in describe_allowed(annotation).split(","))
    elif annotation is bool:
        text = "true or false"
    elif annotation is int:
        text = "integer"
    elif annotation is float:
        text = "number"
    elif annotation is str:
        text = "text"
    elif origin is tuple and Ellipsis in typing.get_args(annotation):
        text = "[number, number] (2-D) or [number, number, number] (3-D)"
    elif origin is tuple:
        text = "[" + ", ".join(_type_text(a) for a in typing.get_args(annotation)) + "]"
    elif origin is list:
        text = f"list of {_type_text(typing.get_args(annotation)[0])}" if typing.get_args(annotation) else "list"
    elif origin is dict:
        text = "mapping of dotted keys to " + _type_text(typing.get_args(annotation)[1]).replace("object", "values")
    elif is_model(annotation):
        text = "mapping"
    elif annotation is object:
        text = "object"
    else:
        text = getattr(annotation, "__name__", str(annotation))
    return text + " or `null`" if optional else text


def _value_text(value) -> str:
    if isinstance(value, Enum):
        value = value.value
    if value is None:
        return "`null`"
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, tuple):
        return "`[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value) + "]`"
    if isinstance(value, float):
        return f"`{value:g}`"
    if value == "":
        return '`""`'
    return f"`{value}`"


def _default_text(field) -> str:
    if field.default is PydanticUndefined and field.default_factory is None:
        return "**required**"
    if field.default_factory is not None:
        made = field.default_factory()
        if isinstance(made, list):
            return "`[" + ", ".join(str(v) for v in made) + "]`"
        return "`{}`" if made == {} else "(section)"
    return _value_text(field.default)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _table(model: type[BaseModel], prefix: str) -> list[str]:
    rows = ["| key | type | default | unit | range | description |", "|---|---|---|---|---|---|"]
    for name, field in model.model_fields.items():
        annotation = strip_optional(field.annotation)
        if is_model(annotation):
            continue  # a section of its own
        if typing.get_origin(annotation) is list and is_model(typing.get_args(annotation)[0]):
            continue
        unit = (field.json_schema_extra or {}).get("unit", "") if isinstance(field.json_schema_extra, dict) else ""
        rows.append("| " + " | ".join(_cell(c) for c in (
            f"`{prefix}{name}`", _type_text(field.annotation), _default_text(field), unit, range_text(field, ", "),
            field.description or "")) + " |")
    return rows


def _sections(model: type[BaseModel], prefix: str = ""):
    """(heading key, model, key prefix) for the model and each of its nested sections, depth first."""
    yield prefix.rstrip(".") or None, model, prefix
    for name, field in model.model_fields.items():
        annotation = strip_optional(field.annotation)
        if is_model(annotation):
            yield from _sections(annotation, f"{prefix}{name}.")
        elif typing.get_origin(annotation) is list and is_model(typing.get_args(annotation)[0]):
            yield from _sections(typing.get_args(annotation)[0], f"{prefix}{name}.N.")


def generate() -> str:
    out = [
        "# Config reference",
        "",
        "Generated from the models in `isphcli/config/models.py` by `python -m isphcli.config.docs_page > "
        "docs/config.md`; a test checks that this file is up to date. Do not edit it by hand.",
        "",
        "All physical inputs are dimensionless (lengths in the reference length L, the body diameter; velocities",
        "in the case's reference velocity U; times in L/U; densities in ρ_f; viscosities in μ_f). Unit `1` means",
        "a pure number. Unknown keys are an error. Any key can be overridden on the command line with",
        "`--set KEY=VALUE` (the value is YAML; list items by index, `--set bodies.0.center=[4,16]`).",
        "",
        "## Case config",
        "",
    ]
    for heading, model, prefix in _sections(CaseConfig):
        if heading is not None:
            out += [f"### `{heading}`", ""]
            if model.__doc__ and model.__doc__.strip() and model.__doc__ is not BaseModel.__doc__:
                out += [model.__doc__.strip(), ""]
        out += _table(model, prefix) + [""]
    out += [
        "`bodies` is a list; `bodies.N.…` is the N-th body (from 0).",
        "",
        "### Checks across sections",
        "",
        "Besides the per-key types and ranges, a case config is rejected when:",
        "",
        "- `domain.width` or `domain.height` times `numerics.resolution` is not a whole number of particles;",
        "- a periodic direction is shorter than twice the neighbour reach (3h plus the Verlet skin);",
        "- two bodies share a name;",
        "- a body's outline (the ellipse itself, not its circumscribed circle) does not lie inside the domain, clear",
        "  of every wall by at least one particle spacing (along a periodic direction: clear of its own image);",
        "- a body has fewer than 4 particles across its smallest dimension (a disc's diameter, an ellipse's minor",
        "  axis, `diameter / aspect_ratio`);",
        "- the outlines of two bodies overlap or are closer than one particle spacing (across a periodic boundary",
        "  too);",
        "- a `disc` has `aspect_ratio` other than 1;",
        "- `initial_flow.kind` is `case` and `case` is not one of the benchmark names (`sdd`, `ddd`, `sdr`, `sdm`,",
        "  `sed`, `poiseuille`, `couette`, `taylor_green`, `hydrostatic`): `case` is a label and selects nothing,",
        "  the value `case` only reads the configs and run files of earlier versions, whose default it was.",
        "",
        "The clearances are those of the initial placement: an ellipse that turns sweeps its circumscribed circle, so",
        "one placed flat close to a wall may come nearer to it as it moves (`contact` governs that).",
        "",
        "## Study file",
        "",
        "A study names a base case config and the keys to vary. Its cases are the cartesian product of",
        "`vary`, then each entry of `cases`; every case gets `set`, then its own values (and `--set` on the",
        "command line last). A case's id is built from its varied values, e.g. `scheme=WHM,viscosity_ratio=100`.",
        "With a `sample:` section, each of them is run at every sample point (`sample` below; grids and samples",
        "in full: [docs/studies.md](studies.md)).",
        "",
    ]
    out += _table(StudyConfig, "") + [""]
    out += [
        "### `sample`",
        "",
        "Points drawn from distributions of some keys, each point a case with the id `sample=NNN`, its index in",
        "the design.",
        "",
    ]
    out += _table(Sample, "sample.") + [""]
    out += ["### `sample.parameters.KEY`", "", SampledParameter.__doc__.strip(), ""]
    out += _table(SampledParameter, "sample.parameters.KEY.") + [""]
    return "\n".join(out)


if __name__ == "__main__":
    print(generate(), end="")
