"""docs/config.md is generated from the models; it must match them."""

from __future__ import annotations

from tests.isph_testing import REPO
from isphcli.config.schema import all_keys
from isphcli.config.models import CaseConfig
from isphcli.config.docs_page import generate


def test_docs_config_md_is_up_to_date():
    committed = (REPO / "docs" / "config.md").read_text(encoding="utf-8")
    assert committed == generate(), (
        "docs/config.md is out of date: run `python -m isphcli.config.docs_page > docs/config.md`")


def test_every_key_is_documented_with_its_unit():
    text = generate()
    for key in all_keys(CaseConfig):
        if key == "bodies":
            continue  # a list, documented as the bodies.N section
        assert f"`{key.replace('bodies.0.', 'bodies.N.')}`" in text, key
    assert "| `numerics.scheme` | one of: `WHM`, `WAM` | `WHM` |" in text
    assert "| `time.end` | number | `1` | L/U | > 0 |" in text
