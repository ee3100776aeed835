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
        for path in block.files:
            assert (REPO / path).is_file(), f"{name}: {path}"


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
        for path in block.files:
            target = tmp_path / path
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / path, target)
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


# one row of each of the other block types, as the stored files and the package's references give it
RENDERED_ROWS = {
    # resolution_implicit.csv, D/Δx = 36: y_c 7.04724, v_c −0.353883, rel_diff_v_c 0.00734183
    "sdd_resolution": "| y_c(30) | 7.0217 | 6.8527 | 6.9739 | 7.0860 | 7.0225 | 7.0505 | 7.1177 | 7.0472 |",
    "sdd_body_mass": ("| v_c(30), geometric mass | −0.3565 | −0.3506 | −0.3502 | −0.3500 | −0.3513 | −0.3518 "
                      "| −0.3517 |"),
    "sdd_shifting": "| Δv_c / abs v_c |  | −1.9 % | +0.2 % | +0.6 % | +0.8 % |",
    # sdr_d8.csv, Re_p = 0.1: omega_over_shear −0.482512; creeping_flow.confined_rotation_rate(0.25, 2) = −0.482223
    "sdr_d8": "| 0.1 | 0.25 | 0.4822 | 0.4825 | +0.06 % | 0.44 % |",
    "sdd_creeping": "| 10 | 0.00185982 | 0.00193275 (+3.92 %) | 0.00188962 (+1.60 %) | 2.32 % |",
    "sdd_creeping_body_relative": "| 24 | 0.00185982 | 0.00189074 (+1.66 %) | 0.00187519 (+0.83 %) | not run |",
    "sed_xia": "| 32 | 1.3014 | +0.48 % | 16.9° (−1.7 %) | 0.514 (−0.4 %) | 21.49 | 0.62° |  |  |",
    "dkt_uhlmann_resolution": ("| tumbling: the fall order inverts (s) | 0.280 | 0.267 (−0.013) | none by 0.30 "
                               "| 0.252 (−0.028) |"),
    "dkt_uhlmann_body_relative": ("| peak fall speed, trailing (cm/s, at s) | 19.3 (0.165) | 20.6 (0.172), +6.8 % | "
                                  "21.3 (0.214), +10.5 % |"),
}


@pytest.mark.parametrize("name", sorted(RENDERED_ROWS))
def test_each_block_type_renders_its_files_and_names_them_and_its_reference(name):
    table = rp.BLOCKS[name].render(REPO)
    assert RENDERED_ROWS[name] in table.split("\n"), table
    note = table.split("\n")[-1]
    assert note.startswith(f"(Generated by `{rp.COMMAND}` from ") and "reference: " in note
    for path in rp.BLOCKS[name].files:
        assert f"`{path}`" in note


def test_the_published_side_comes_from_the_package():
    from isphcli.studies.published import UHLMANN2005_DKT, XIA2009_SED_EVENTS

    sed = rp.BLOCKS["sed_xia"].render(REPO)
    assert f"| {XIA2009_SED_EVENTS['terminal_speed_cm_s']:.4f} |" in sed
    uhlmann = rp.BLOCKS["dkt_uhlmann_resolution"].render(REPO)
    assert f"{UHLMANN2005_DKT['trailing'][-1][1]:.3f} / {UHLMANN2005_DKT['leading'][-1][1]:.3f}" in uhlmann


# per block, a number of its row above and a changed value
CHANGED = {"sdd_resolution": ("7.0472", "7.0473"), "sdd_body_mass": ("−0.3517", "−0.3516"),
           "sdd_shifting": ("+0.8 %", "+0.9 %"), "sdr_d8": ("0.4825", "0.4826"),
           "sdd_creeping": ("+3.92 %", "+3.93 %"), "sdd_creeping_body_relative": ("+1.66 %", "+1.67 %"),
           "sed_xia": ("1.3014", "1.3015"), "dkt_uhlmann_resolution": ("0.267", "0.268"),
           "dkt_uhlmann_body_relative": ("+10.5 %", "+10.6 %")}


@pytest.mark.parametrize("name", sorted(CHANGED))
def test_a_changed_number_in_any_block_fails_the_check(tmp_path, name):
    row, (old, new) = RENDERED_ROWS[name], CHANGED[name]
    assert old in row
    text = PAGE.read_text(encoding="utf-8")
    assert text.count(row) == 1, name
    page = _page_copy(tmp_path, text.replace(row, row.replace(old, new, 1)))
    assert rp.update_page(page, tmp_path, check=True) == [name]


@pytest.mark.parametrize("path, old, new, name", [
    ("studies/results/sdr_d8.csv", "-0.482512", "-0.492512", "sdr_d8"),
    ("studies/results/dkt_uhlmann_resolution.csv", "0.0750517", "0.0850517", "dkt_uhlmann_resolution"),
])
def test_a_changed_stored_file_changes_its_table(tmp_path, path, old, new, name):
    page = _page_copy(tmp_path, PAGE.read_text(encoding="utf-8"))
    stored = tmp_path / path
    assert old in stored.read_text()
    stored.write_text(stored.read_text().replace(old, new))
    assert rp.update_page(page, tmp_path, check=True) == [name]


@pytest.mark.parametrize("path, old, new, message", [
    ("studies/results/sdr_d8.csv", "-0.482223", "-0.49", "creeping-flow rate"),
    ("studies/results/sed_xia.csv", "1.2952", "1.3", "ref_terminal_speed_cm_s"),
    ("studies/results/dkt_uhlmann_resolution.csv", ",0.28,", ",0.29,", "ref_tumbling_time_s"),
    ("studies/results/shifting_d10_implicit.csv", "7.0217", "7.0218", "the paper's y_c"),
])
def test_a_stored_reference_that_is_not_the_packages_is_refused(tmp_path, path, old, new, message):
    _page_copy(tmp_path, "")
    stored = tmp_path / path
    stored.write_text(stored.read_text().replace(old, new))
    name = next(n for n, b in rp.BLOCKS.items() if path in b.files)
    with pytest.raises(rp.PageError, match=message):
        rp.BLOCKS[name].render(tmp_path)
