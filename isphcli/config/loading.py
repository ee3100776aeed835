"""Reading case and study files: the entry points ``load_case``, ``load_study`` and ``load_any``.

Every problem becomes a ``ConfigError`` naming the file (and line), the key and what is allowed. The
work is done by one module per job:

* ``schema``: the models' key space (dotted keys, allowed values, bounds);
* ``errors``: ``ConfigError`` and the translation of pydantic's errors;
* ``documents``: YAML files and the line of every key; ``overrides``: ``--set`` and dotted keys;
* ``validation`` (with ``runnable``, the checks across fields): a mapping to a checked ``CaseConfig``;
* ``study``: study expansion and case ids; ``identity``: resolved YAML, config hash, stored configs.

The names below them are importable from here as before.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .documents import YamlDocument, is_study_file, read_yaml, yaml_lines
from .errors import ConfigError, error_from_pydantic, suggest_key, unknown_key_error, validate_model
from .identity import (config_hash, read_resolved, resolved_yaml, run_identity, same_run, state_hash,
                       with_current_defaults)
from .models import CaseConfig
from .overrides import apply_overrides, dotted_value, parse_set_options
from .schema import all_keys, bounds_of, describe_allowed, is_model, range_text, strip_optional
from .study import Study, StudyCase, case_id_for, load_study, short_names
from .validation import config_from_mapping, fill_empty_sections


def load_case(path: str | Path, overrides: dict[str, Any] | None = None) -> CaseConfig:
    """Read a case config, apply dotted overrides (from ``--set``), validate; ``ConfigError`` on any problem."""
    doc = read_yaml(path)
    if is_study_file(doc.data):
        raise ConfigError(path, "base", "this is a study file, not a case config",
                          hint="isph run takes a case config (it starts with `case:`); "
                               "`isph validate` checks and expands a study")
    return config_from_mapping(doc.data, overrides or {}, file=path, doc=doc)


def load_any(path: str | Path, overrides: dict[str, Any] | None = None) -> CaseConfig | Study:
    """A case config or a study, whichever the file is (a study file has ``base:`` and no ``case:``)."""
    doc = read_yaml(path)
    if is_study_file(doc.data):
        return load_study(path, overrides)
    return config_from_mapping(doc.data, overrides or {}, file=path, doc=doc)


__all__ = [
    "ConfigError", "Study", "StudyCase", "YamlDocument", "all_keys", "apply_overrides", "bounds_of", "case_id_for",
    "config_from_mapping", "config_hash", "describe_allowed", "dotted_value", "error_from_pydantic",
    "fill_empty_sections", "is_model", "is_study_file", "load_any", "load_case", "load_study", "parse_set_options",
    "range_text", "read_resolved", "read_yaml", "resolved_yaml", "run_identity", "same_run", "short_names",
    "state_hash", "strip_optional", "suggest_key", "unknown_key_error", "validate_model", "with_current_defaults",
    "yaml_lines",
]
