"""Single disc descent against Table 1 of the paper: its report columns and the reference points its figures
mark (the published values themselves: ``studies/published.py``)."""

from __future__ import annotations

import math

from ...config.overrides import dotted_value
from ..published import Table1Row, table1_row


def table1_reference(case) -> Table1Row | None:
    """The paper's Table-1 row for the case's scheme and viscosity ratio, or None when it has none."""
    return table1_row(dotted_value(case.config, "numerics.scheme"),
                      dotted_value(case.config, "numerics.viscosity_ratio") or math.nan)


def table1_columns(case, b: int, row: dict, crossing_time, value_at, relative_difference) -> dict:
    """(a) the paper's y_c, v_c and the relative differences at the sample time (``row``'s y_c, v_c); (b) the
    time the disc passes the paper's y_c and its v_c then, which does not depend on the sample time."""
    ref = table1_reference(case)
    py, pv = (ref.y_c, ref.v_c) if ref else (math.nan, math.nan)
    out = dict(paper_y_c=py, paper_v_c=pv, rel_diff_y_c=relative_difference(row["y_c"], py),
               rel_diff_v_c=relative_difference(row["v_c"], pv))
    tp = crossing_time(case.time, case.series["body_y"][:, b], py) if ref else math.nan
    vp = value_at(case.time, case.series["body_v"][:, b], tp) if math.isfinite(tp) else math.nan
    out.update(t_pass=tp, v_c_at_pass=vp, rel_diff_v_c_at_pass=relative_difference(vp, pv))
    return out
