"""The committed example assessments (reports/<material>/results.json) meet the review bar
of issue 19: every onset confirmed in bulk, a Grain Code cargo without an IMSBC band, one
governing provision, a complete uncertainty, and a report that renders from its
results.json with every variable present and no NaN, inf or None printed."""
import json
import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REPORTS = sorted(p for p in (ROOT / "reports").glob("*/results.json"))


def _summary(html):
    return html[html.index("Summary"):html.index("Limits of the model")]


def test_there_are_committed_reports():
    assert len(REPORTS) >= 6, [p.parent.name for p in REPORTS]


@pytest.mark.parametrize("path", REPORTS, ids=[p.parent.name for p in REPORTS])
def test_a_committed_report_meets_the_review_bar(path, tmp_path):
    from imsbc_tool.report.html import render_report
    results = json.loads(path.read_text())
    tilt = results.get("tilt") or {}
    if tilt.get("in_scope"):
        for f in tilt["fillings"]:
            if f["onset_angle_deg"] is not None:
                # the slide reached 1 d (bulk); an unconfirmed one must say so
                assert f["confirmed"] or "not confirmed" in f["message"], (path, f["seed"])
        unc = tilt["uncertainty"]
        assert unc and unc["ci95_deg"] is not None
        assert any(c["kind"] == "fillings" for c in unc["components"])
    provenance = results["provenance"]
    assert provenance.get("commit") and provenance.get("git_describe"), path
    assert not provenance["git_describe"].endswith("-dirty"), path
    out = tmp_path / path.parent.name
    shutil.copytree(path.parent, out, ignore=shutil.ignore_patterns(".checkpoint"))
    html = render_report(results, out, strict=True).read_text()
    text = re.sub(r"<[^>]+>", " ", re.sub(r"<style.*?</style>", " ", html, flags=re.S))
    bad = re.search(r"\b(nan|inf)\b", text, re.IGNORECASE) or re.search(r"\bNone\b", text)
    assert not bad, (path, text[max(bad.start() - 80, 0):bad.end() + 80] if bad else "")
    assert not re.search(r"\(\s*\)|\(or\s+d\b", text), path
    summary = _summary(html)
    if results["material"].get("code") == "grain_code":
        assert "<th>IMSBC band</th>" not in summary and "dh limit" not in summary
        assert "International Grain Code" in summary
    elif tilt.get("in_scope") and tilt.get("angle_of_repose_deg") is not None:
        # exactly one of the bands' provisions, in the Code's words, is stated
        from html import unescape
        from imsbc_tool.regulation.constants import PROVISION_TEXT
        stated = unescape(re.sub(r"<[^>]+>", " ", summary))
        assert sum(stated.count(t) for t in PROVISION_TEXT.values()) == 1, path
