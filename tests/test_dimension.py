"""The 2D plane against a 3D slab (issue 12, item 6) as a component of the complete
uncertainty (imsbc_tool.analysis.dimension): the rule on rows with known answers, and
SERIES against the committed studies it transcribes."""
import json
import math
from pathlib import Path

import pytest

from imsbc_tool.analysis import dimension as D
from imsbc_tool.analysis.uncertainty import student_t

ROOT = Path(__file__).resolve().parents[1]


def test_a_2d_assessment_counts_the_largest_measured_difference(monkeypatch):
    """Two materials: plane 25 +- 2 (4) against slab 27 +- 3 (4), and plane 30 +- 1 (4)
    against its deepest slab, 12 d, 31 +- 1 (4). b = -2 and -1, se = sqrt(4/4 + 9/4) =
    1.803 and sqrt(0.5) = 0.707; u = sqrt(b^2 + se^2) = 2.693 and 1.225: the first
    counts."""
    monkeypatch.setattr(D, "SERIES", {
        "a": (D.DimensionRow(0, 25.0, 2.0, 4), D.DimensionRow(6, 27.0, 3.0, 4)),
        "b": (D.DimensionRow(0, 30.0, 1.0, 4), D.DimensionRow(6, 30.5, 1.0, 4),
              D.DimensionRow(12, 31.0, 1.0, 4))})
    comp, reason = D.dimension_component(2)
    assert reason is None and comp.kind == comp.name == "dimension"
    se = math.sqrt(4 / 4 + 9 / 4)
    assert comp.std_deg == pytest.approx(math.sqrt(4 + se * se), rel=1e-12)
    assert comp.coverage_factor == pytest.approx(student_t(comp.dof))
    assert "a 25.0 against 27.0 deg" in comp.basis and "difference -2.00 deg" in comp.basis
    assert "(the others: b (12 d): -1.00 +- 0.71 deg)" in comp.basis
    assert "a periodic slab 6 mean diameters deep" in comp.basis


def test_each_material_is_held_against_its_deepest_slab(monkeypatch):
    """Plane 22 +- 1 (4), slabs 6 d 23 +- 1 (4) and 12 d 25 +- 1 (4), and a 3 d slab below
    SLAB_DEPTH_D that never counts: b = -3 against the 12 d slab, se = sqrt(1/4 + 1/4),
    u = sqrt(9 + 0.5) = 3.082; with only the 3 d slab, nothing is measured."""
    monkeypatch.setattr(D, "SERIES", {
        "g": (D.DimensionRow(0, 22.0, 1.0, 4), D.DimensionRow(3, 40.0, 1.0, 4),
              D.DimensionRow(12, 25.0, 1.0, 4), D.DimensionRow(6, 23.0, 1.0, 4))})
    comp, reason = D.dimension_component(2)
    assert reason is None
    assert comp.std_deg == pytest.approx(math.sqrt(9 + 0.5), rel=1e-12)
    assert "a periodic slab 12 mean diameters deep" in comp.basis
    assert "a 12 d slab and a deeper one" in D.dimension_note(2)
    monkeypatch.setattr(D, "SERIES", {
        "g": (D.DimensionRow(0, 22.0, 1.0, 4), D.DimensionRow(3, 40.0, 1.0, 4))})
    comp, reason = D.dimension_component(2)
    assert comp is None and "was not measured" in reason


def test_a_3d_box_or_no_measurement_counts_nothing_and_says_why(monkeypatch):
    comp, reason = D.dimension_component(3, 4.0)
    assert comp is None and "a periodic slab 4 mean diameters deep" in reason
    comp, reason = D.dimension_component(3, 0.0, side_walls=True)
    assert comp is None and "the box with side walls" in reason
    monkeypatch.setattr(D, "SERIES", {"a": (D.DimensionRow(0, 25.0, 2.0, 4),)})
    comp, reason = D.dimension_component(2)
    assert comp is None and "was not measured" in reason
    assert "deeper one" in D.dimension_note(2)
    assert "this 4 d periodic slab" in D.dimension_note(3, 4.0)
    assert "box with side walls" in D.dimension_note(3, 0.0, True)


def test_the_series_is_the_committed_studies_numbers():
    """SERIES transcribes reports/trade/*_dimension/trade.json: every row's mean, std and
    number of fillings, to the digits written."""
    assert D.SERIES, "no measured row"
    for name, rows in D.SERIES.items():
        study = ROOT / "reports" / "trade" / D.STUDIES[name] / "trade.json"
        t = json.loads(study.read_text())
        by_depth = {}
        for r in t["rows"] + [t["reference"]]:
            by_depth[float(r.get("value") or 0.0)] = r
        for row in rows:
            r = by_depth[row.depth_d]
            assert row.angle_deg == pytest.approx(r["angle_of_repose_deg"], abs=5e-4)
            assert row.std_deg == pytest.approx(r["angle_std_deg"], abs=5e-4)
            assert row.fillings == r["fillings"]


@pytest.mark.parametrize("row, said", [
    (dict(depth_d=6.0, angle_deg=25.0, std_deg=1.0, fillings=1), "fillings = 1"),
    (dict(depth_d=6.0, angle_deg=25.0, std_deg=-1.0, fillings=4), "std_deg = -1.0"),
    (dict(depth_d=6.0, angle_deg=math.nan, std_deg=1.0, fillings=4), "angle_deg = nan"),
])
def test_a_row_that_cannot_give_a_spread_is_refused(row, said):
    with pytest.raises(ValueError, match=f"DimensionRow.{said}"):
        D.DimensionRow(**row)
