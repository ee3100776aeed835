"""docs/results.md's generated tables against the stored report tables they are made from (isphcli/studies/
results_page.py): the page fails the suite when a number in a generated block is not the stored runs'."""

from __future__ import annotations

import shutil

import pytest

from isphcli.studies import results_page as rp
from isphcli.studies.published import TABLE1
from tests.isph_testing import REPO, run_isph

PAGE = REPO / "docs" / "results.md"


def test_the_results_page_tables_are_those_of_the_stored_runs():
    text = PAGE.read_text(encoding="utf-8")
    _, changed = rp.regenerate(text, REPO)
    assert not changed, (f"docs/results.md: the generated table(s) {', '.join(changed)} differ from the stored runs "
                         f"they name (studies/results/); regenerate the page with: {rp.COMMAND}")
    assert not rp.missing_blocks(text), f"docs/results.md lacks the generated block(s) {rp.missing_blocks(text)}"


def test_every_generated_table_names_stored_files_that_exist():
    for name, block in rp.BLOCKS.items():
        for run in block.runs:
            assert (REPO / run.path).is_file(), f"{name}: {run.path}"


def test_a_generated_table_carries_the_stored_numbers_and_the_papers():
    table = rp.BLOCKS["table1_d18_implicit"].render(REPO)
    whm100 = next(line for line in table.split("\n") if line.startswith("| WHM | 100 |"))
    # studies/results/table1_d18_implicit.csv: y_c 7.0505, v_c −0.352982, rel_diff_v_c 0.00986832
    assert whm100 == "| WHM | 100 | 7.0217 | 7.0505 | +0.029 | −0.3565 | −0.3530 | +1.0 % | — |"
    assert len([line for line in table.split("\n") if line.startswith("| WHM |") or line.startswith("| WAM |")]) \
        == len(TABLE1)


def _page_copy(tmp_path, text: str):
    """The page and the stored files its blocks name, laid out as in the repository under ``tmp_path``."""
    (tmp_path / "docs").mkdir()
    page = tmp_path / "docs" / "results.md"
    page.write_text(text, encoding="utf-8")
    for block in rp.BLOCKS.values():
        for run in block.runs:
            target = tmp_path / run.path
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / run.path, target)
    return page


def test_the_check_fails_on_a_changed_number_and_names_the_command_and_the_rewrite_restores_it(tmp_path):
    text = PAGE.read_text(encoding="utf-8")
    row = "| WHM | 100 | 7.0217 | 7.0505 | +0.029 | −0.3565 | −0.3530 | +1.0 % | — |"
    assert text.count(row) == 1
    page = _page_copy(tmp_path, text.replace(row, row.replace("7.0505", "7.0506")))
    checked = run_isph("report", "--page", page, "--check", cwd=tmp_path)
    assert checked.returncode == 1, checked.stderr
    assert "table1_d18_implicit" in checked.stderr and "isph report --page" in checked.stderr
    rewritten = run_isph("report", "--page", page, cwd=tmp_path)
    assert rewritten.returncode == 0, rewritten.stderr
    assert page.read_text(encoding="utf-8") == text
    assert run_isph("report", "--page", page, "--check", cwd=tmp_path).returncode == 0


def test_a_changed_stored_file_changes_the_table(tmp_path):
    page = _page_copy(tmp_path, PAGE.read_text(encoding="utf-8"))
    stored = tmp_path / "studies" / "results" / "table1_d10_implicit.csv"
    stored.write_text(stored.read_text().replace("6.9742,", "6.9942,"))
    assert rp.update_page(page, tmp_path, check=True) == ["table1_d10_implicit"]


@pytest.mark.parametrize("text, message", [
    ("<!-- generated: nothing_known -->\n<!-- end generated -->\n", "unknown generated block"),
    ("<!-- generated: table1_d18_implicit -->\n", "has no <!-- end generated -->"),
    ("<!-- end generated -->\n", "without a block"),
])
def test_a_broken_block_is_refused(text, message):
    with pytest.raises(rp.PageError, match=message):
        rp.regenerate(text, REPO)


def test_a_missing_stored_file_is_named(tmp_path):
    page = tmp_path / "docs" / "results.md"
    page.parent.mkdir()
    page.write_text("<!-- generated: table1_d10_explicit -->\n<!-- end generated -->\n")
    result = run_isph("report", "--page", page, "--check", cwd=tmp_path)
    assert result.returncode == 2
    assert "table1_d10_explicit.csv" in result.stderr and "cannot be read" in result.stderr
