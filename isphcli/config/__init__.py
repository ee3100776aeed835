"""Case and study configuration: pydantic models, YAML loading, dotted overrides."""

from .models import CaseConfig, StudyConfig

__all__ = ["CaseConfig", "StudyConfig"]
