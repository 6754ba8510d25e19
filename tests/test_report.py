"""The HTML report renders from a stored results.json alone (no simulation); batch index,
VTK export (read back with meshio), GIF animation, and the PDF print in headless Chromium."""
import json
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from imsbc_tool.experiments.tilting_box import Frame
from imsbc_tool.report.files import write_arrays
from imsbc_tool.report.html import render_report

def _grains(n=40, seed=0):
    """n grains in a 96 x 32 mm box, its wall particles, and three frames of a tilt."""
    rng = np.random.default_rng(seed)
    pos = np.column_stack([rng.uniform(0.002, 0.094, n), rng.uniform(0.002, 0.03, n)])
    walls = np.column_stack([np.linspace(-0.0015, 0.0975, 34), np.full(34, -0.0015)])
    frames = [Frame(time_s=10.0 * k, angle_deg=3.0 * k, positions_m=pos.astype(np.float32),
                    velocities_m_per_s=rng.normal(0, 1e-3, (n, 2)).astype(np.float32),
                    forces_n=rng.normal(0, 1e-4, (n, 2)).astype(np.float32),
                    active=np.arange(n) >= k) for k in range(3)]
    snap = {"angle_deg": np.array([0.0, 3.0, 6.0]), "time_s": np.array([0.0, 10.0, 20.0]),
            "positions_m": np.stack([f.positions_m for f in frames]),
            "speed_m_per_s": np.stack([np.hypot(*f.velocities_m_per_s.T) for f in frames]),
            "active": np.stack([f.active for f in frames]),
            "radii_m": np.full(n, 1.5e-3, np.float32), "wall_positions_m": walls,
            "wall_radii_m": np.full(len(walls), 1.5e-3)}
    return frames, snap


def _folder_with_outputs(tmp_path, results):
    (tmp_path / "tilt_filling_0.csv").write_text(
        "time_s,angle_deg,com_x_m,com_y_m,particles,downslope_d\n0,0,0.05,0.01,380,0\n"
        "10,30,0.0499,0.01,380,0.03\n11,31,0.048,0.01,380,0.7\n"
        "12,32,0.046,0.01,377,1.3\n")
    write_arrays(tmp_path / "tilt_snapshots_0.npz", _grains()[1])
    return render_report(results, tmp_path)


def test_report_renders_escapes_and_warns(tmp_path, stored_results):
    html = _folder_with_outputs(tmp_path, stored_results).read_text()
    assert "<script>alert" not in html and "&lt;script&gt;" in html
    assert "BORDERLINE" in html and "Group A cargo" in html
    assert "31.0 deg" in html and "28 to 35 deg" in html   # angle, schedule beside it
    for src in re.findall(r'<img src="([^"]+)"', html):
        assert (tmp_path / src).exists()
    figures = set(re.findall(r'<img src="([^"]+)"', html))
    assert {"fig_tilt_displacement.png", "fig_tilt_traces.png", "fig_tilt_snapshots_0.png",
            "fig_restitution.png"} <= figures
    assert "Two-dimensional" in html and "Softened stiffness" in html
    assert "liquefaction is outside this assessment" in html     # Group A, before the summary
    assert html.index("liquefaction is outside") < html.index("Summary")


def test_report_without_optional_parts(tmp_path, stored_results):
    """An old or partial results.json (no tilt, no curve, no provenance) still renders."""
    r = {k: v for k, v in stored_results.items() if k not in ("tilt", "restitution_curve")}
    r["material"] = {**r["material"], "group": "C", "liable_to_liquefy": False,
                     "schedule_angle_of_repose_deg": None,
                     "schedule_angle_not_applicable": True}
    html = render_report(r, tmp_path).read_text()
    assert "Not applicable" in html and "Group A" not in html
    assert "<img" not in html


def test_vtk_files_read_back(tmp_path):
    """Each frame's .vtu holds the active particles' positions, velocities, forces and radii
    as written; the .pvd series lists the frames in time order plus the walls."""
    import meshio
    from imsbc_tool.report.export import write_vtk
    frames, snap = _grains()
    pvd = write_vtk(frames, snap, tmp_path, "tilt_0")
    sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    assert [d.get("file") for d in sets] == [f"tilt_0_{k:04d}.vtu" for k in range(3)] + [
        "tilt_0_walls.vtu"]
    assert [float(d.get("timestep")) for d in sets[:3]] == [0.0, 10.0, 20.0]
    for k, f in enumerate(frames):
        mesh = meshio.read(tmp_path / f"tilt_0_{k:04d}.vtu")
        a = f.active
        assert mesh.points.shape == (a.sum(), 3)
        np.testing.assert_allclose(mesh.points[:, :2], f.positions_m[a], rtol=1e-6)
        np.testing.assert_array_equal(mesh.points[:, 2], 0.0)
        np.testing.assert_allclose(mesh.point_data["velocity_m_per_s"][:, :2],
                                   f.velocities_m_per_s[a], rtol=1e-6)
        np.testing.assert_allclose(mesh.point_data["force_n"][:, :2], f.forces_n[a], rtol=1e-6)
        np.testing.assert_allclose(mesh.point_data["radius_m"], snap["radii_m"][a], rtol=1e-6)
    walls = meshio.read(tmp_path / "tilt_0_walls.vtu")
    np.testing.assert_allclose(walls.points[:, :2], snap["wall_positions_m"])


def test_animation_has_one_image_per_frame(tmp_path):
    from PIL import Image

    from imsbc_tool.report.export import write_animation
    frames, snap = _grains()
    path = write_animation(frames, snap, tmp_path / "tilt.gif")
    with Image.open(path) as gif:
        assert gif.format == "GIF" and gif.n_frames == len(frames)


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_prints_to_pdf_in_headless_chromium(tmp_path, stored_results):
    """Needs Chromium: .ci/run installs it and sets IMSBC_REQUIRE_CHROMIUM=1, so in CI a
    missing browser fails this test instead of skipping it; elsewhere it skips."""
    if CHROMIUM is None:
        if os.environ.get("IMSBC_REQUIRE_CHROMIUM") == "1":
            pytest.fail("IMSBC_REQUIRE_CHROMIUM=1 but no chromium on PATH")
        pytest.skip("Chromium not installed (.ci/run installs it)")
    html = _folder_with_outputs(tmp_path, stored_results)
    pdf = tmp_path / "report.pdf"
    subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    f"--user-data-dir={tmp_path / 'profile'}", "--no-pdf-header-footer",
                    f"--print-to-pdf={pdf}", html.as_uri()],
                   check=True, capture_output=True, timeout=120)
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF")
    pages = len(re.findall(rb"/Type\s*/Page[^s]", data))
    assert pages >= 1
    assert b"/Subtype /Image" in data or b"/Subtype/Image" in data     # the figures are in it


def test_report_includes_a_trade_study_of_the_same_material(tmp_path, stored_results):
    trade = {"schema": "imsbc-tool/trade/1", "material": {"name": "x", "file": "m.yaml",
                                                          "sha256": stored_results["material"]["sha256"]},
             "tests": ["tilt"], "rate_deg_per_s": 0.3, "seed": 0, "interrupted": False,
             "reference": {"label": "reference", "runtime_s": 100.0,
                           "angle_of_repose_deg": 30.0, "sway_critical_frequency_hz": None,
                           "heave_critical_frequency_hz": None},
             "rows": [{"label": "quick", "runtime_s": 1.0, "speedup": 100.0,
                       "angle_of_repose_deg": 31.0, "error_angle_deg": 1.0,
                       "error_angle_se_deg": 0.4, "sway_critical_frequency_hz": None,
                       "error_sway_rel": None, "heave_critical_frequency_hz": None,
                       "error_heave_rel": None}]}
    (tmp_path / "trade.json").write_text(json.dumps(trade))
    html = _folder_with_outputs(tmp_path, stored_results).read_text()
    assert "Speed against accuracy" in html and "+1.00" in html and "100.0x" in html
    assert (tmp_path / "fig_trade.png").exists()
    # a study of another material is not shown
    trade["material"]["sha256"] = "other"
    (tmp_path / "trade.json").write_text(json.dumps(trade))
    assert "Speed against accuracy" not in render_report(stored_results, tmp_path).read_text()


def test_a_borderline_result_states_one_governing_provision(tmp_path, stored_results):
    """31 +- 2 deg spans the <= 30 and 30-35 bands: the summary gives the conservative
    (<= 30, Grain Code) provision as the governing one, with its reason, once, and not the
    30-35 band's dh limit beside it."""
    html = _folder_with_outputs(tmp_path, stored_results).read_text()
    summary = html[html.index("Summary"):html.index("Limits of the model")]
    assert summary.count("Governing provision") == 1
    assert "Provision applied" in summary and "International Grain Code" in summary
    assert "max 1.5 m" not in summary and "dh limit" not in summary


def test_a_grain_code_cargo_gets_no_imsbc_band(tmp_path, stored_results):
    """A cargo carried under the Grain Code: the angle and the Grain Code's context, no
    band, provision or dh limit, in the report and the batch index."""
    from imsbc_tool.experiments.assessment import tilt_section
    from imsbc_tool.experiments.tilting_box import TiltResult
    from imsbc_tool.regulation.constants import GRAIN_CODE_CONTEXT
    from imsbc_tool.report import render_batch_index
    tilt = TiltResult(rate_deg_per_s=0.3, box_length_m=0.192, box_height_m=0.064,
                      stiffness_scale=0.01, fillings=[], angle_of_repose_deg=32.0,
                      std_deg=1.5, interrupted=False, no_onset_message=None)
    section = tilt_section(tilt, beam_m=32.0, code="grain_code")
    assert section["classification"] is None and section["grain_code"] == GRAIN_CODE_CONTEXT
    r = stored_results
    r["material"]["code"] = "grain_code"
    r["tilt"]["classification"] = None
    r["tilt"]["grain_code"] = GRAIN_CODE_CONTEXT
    html = _folder_with_outputs(tmp_path, r).read_text()
    summary = html[html.index("Summary"):html.index("Limits of the model")]
    assert "International Grain Code" in summary and "<th>IMSBC band</th>" not in summary
    assert "dh limit" not in summary and "provision</th>" not in summary.lower()
    index = render_batch_index([{"file": "w.yaml", "folder": ".", "results": r,
                                 "error": None}], tmp_path).read_text()
    assert "Grain Code cargo: no IMSBC band" in index and "31.0" in index


def test_header_gives_job_version_edition_and_the_screening_statement(tmp_path, stored_results):
    """The header names who ran it for whom, the tool's installed version with the git
    description, and the Code's edition; the summary opens with the screening statement."""
    from imsbc_tool.regulation.constants import IMSBC_EDITION, SCREENING_STATEMENT
    r = stored_results
    r["job"] = {"client": "Shipper & Co", "vessel": "MV Example", "sample": "lot 7",
                "analyst": "A. N. Alyst"}
    r["provenance"] = {"date_utc": "2026-12-15T00:00:00+00:00", "tool": "0.1.0",
                       "git_describe": "abc1234-dirty", "cpu_count": 2}
    r["material"].update(bulk_density_kg_per_m3=770.0, stowage_factor_m3_per_t=1.3,
                         moisture_content_percent=0.4, tml_percent=None)
    html = _folder_with_outputs(tmp_path, r).read_text()
    head = html[:html.index("Summary")]
    assert "Shipper &amp; Co" in head and "MV Example" in head and "lot 7" in head
    assert "0.1.0 (abc1234-dirty)" in head
    assert IMSBC_EDITION.split(" (")[0] in head           # 'IMSBC Code, res. MSC.268(85), ...
    assert SCREENING_STATEMENT.replace("'", "&#39;") in html        # jinja escapes the '
    assert "bulk density 770 kg/m3" in html and "stowage factor 1.3 m3/t" in html
    assert "0.4 %" in html


def test_moisture_at_or_above_the_tml_is_not_assessed(tmp_path):
    """A declared moisture content at or above the TML stops the assessment with the
    Code's reason; below it the gate lets it pass."""
    from imsbc_tool.experiments.assessment import assess
    from imsbc_tool.material import load_material
    from imsbc_tool.regulation import moisture_gate
    assert moisture_gate(8.0, 9.0) is None and moisture_gate(None, 9.0) is None
    assert "at or above the Transportable Moisture Limit" in moisture_gate(9.0, 9.0)
    text = open("materials/glass_beads.yaml").read()
    text = text.replace("cohesive: false", "cohesive: false\n  moisture_content_percent: 10\n"
                        "  tml_percent: 9.5")
    path = tmp_path / "wet.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match="moisture content 10 % is at or above the "
                                         "Transportable Moisture Limit 9.5 %"):
        assess(load_material(path), tests=("tilt",), fidelity="quick")


@pytest.mark.parametrize("code, words, not_words", [
    ("imsbc", "the band may be undecided", "half-width reached"),
    ("grain_code", "before the interval's half-width reached its target", "band may be")])
def test_terminal_text_of_max_fillings_fits_the_carriage_code(stored_results, code, words,
                                                              not_words):
    """Fillings until decided that ran out (max_fillings): an IMSBC cargo's band may be
    undecided; a Grain Code cargo has no band, so the text names the half-width instead."""
    from imsbc_tool.report.text import assessment_text
    r = stored_results
    r["material"]["code"] = code
    r["tilt"]["sequential"] = {"stopped_by": "max_fillings"}
    r["tilt"]["stopped_by"] = "max_fillings"
    from pathlib import Path
    text = assessment_text(r, Path("out"))
    assert "stopped by max_fillings" in text and words in text and not_words not in text


def test_restitution_curve_keeps_the_speeds_it_can_resolve(tmp_path):
    """The contacts of a shallow box (stiffness scale 1e-5 for acetate) are too soft for
    a 3 m/s head-on impact (the overlap guard): that speed is listed as failed with the
    engine's reason instead of failing the assessment, the slow ones are simulated and
    match the ODE solve at their speed within 1 %."""
    from imsbc_tool import contact_theory
    from imsbc_tool.experiments.assessment import restitution_curve
    from imsbc_tool.material import load_material
    m = load_material("materials/cellulose_acetate.yaml")
    rc = restitution_curve(m, 1e-5, speeds_m_per_s=(0.01, 3.0))
    assert [f["speed_m_per_s"] for f in rc["failed"]] == [3.0]
    assert "overlap" in rc["failed"][0]["error"] and rc["simulated"][1] is None
    cc = m.contact_constants(1e-5)
    ode = contact_theory.collision(cc.k_mean_n_per_m1p5, cc.m_eff_mean_kg, cc.damping_a_s,
                                   0.01).restitution
    assert rc["simulated"][0] == pytest.approx(ode, rel=1e-2)
    from imsbc_tool.report.figures import restitution
    assert (tmp_path / restitution({"restitution_curve": rc}, tmp_path)).exists()


def test_the_source_is_dirty_for_a_changed_source_file_not_for_a_written_report(tmp_path):
    """provenance's "-dirty": a tracked file changed outside reports/ makes the checkout
    dirty; a report the tool rewrote in reports/ does not (the committed example reports
    are regenerated in the checkout)."""
    import subprocess
    from imsbc_tool.experiments.assessment import source_dirty

    def git(*args):
        subprocess.run(["git", "-C", str(tmp_path), *args], check=True, capture_output=True)
    (tmp_path / "reports" / "glass").mkdir(parents=True)
    (tmp_path / "code.py").write_text("x = 1\n")
    (tmp_path / "reports" / "glass" / "results.json").write_text("{}\n")
    git("init", "-q")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c")
    assert not source_dirty(tmp_path)
    (tmp_path / "reports" / "glass" / "results.json").write_text('{"a": 1}\n')
    (tmp_path / "reports" / "new.txt").write_text("untracked\n")
    assert not source_dirty(tmp_path)
    (tmp_path / "code.py").write_text("x = 2\n")
    assert source_dirty(tmp_path)


def test_report_names_the_rule_that_found_the_fillings_not_limiting(stored_results, tmp_path):
    """Fillings until decided stopped by fillings_not_limiting: the report says so with
    the fillings' standard uncertainty s / sqrt(n) and the other components' u_o, and the
    terminal text names the rule."""
    import math
    from pathlib import Path
    from imsbc_tool.report.html import render_report
    from imsbc_tool.report.text import assessment_text
    from imsbc_tool.analysis.stopping import decide
    import copy
    import numpy as np
    r = stored_results
    t = r["tilt"]
    angles = [29.0, 31.5, 30.2]         # about a band edge: no band is decided
    t["fillings"] = [{**copy.deepcopy(t["fillings"][0]), "seed": k, "onset_angle_deg": a}
                     for k, a in enumerate(angles)]
    t["angle_of_repose_deg"], t["std_deg"] = float(np.mean(angles)), float(np.std(angles,
                                                                               ddof=1))
    seq = {**decide(angles, other_std_deg=100.0).todict(), "other_std_deg": 100.0}
    assert seq["stopped_by"] == "fillings_not_limiting"
    t["sequential"], t["stopped_by"] = seq, seq["stopped_by"]
    html = render_report(r, tmp_path).read_text()
    u_f = t["std_deg"] / math.sqrt(len(t["fillings"]))
    assert (f"by the rule <em>fillings_not_limiting</em> (the fillings' standard uncertainty, "
            f"{u_f:.2f} deg, is at most a third of the other components' combined 100.00 "
            "deg") in html
    assert "stopped by fillings_not_limiting (the fillings' standard uncertainty" in (
        assessment_text(r, Path("out")))


@pytest.mark.parametrize("rel, words", [
    (None, "a pair 5 % either side"),              # a results.json from before the key
    ([0.0, 0.05], "the anchor and 5 % above it"),  # heave before the tolerance-wide pair
    ([0.0, 0.06 / 1.576088], "the anchor and 3.81 % above it"),  # heave at quick
    ([0.1, 0.1], "a pair 10 % either side"),       # sway at quick
    ([0.1, 0.05], "a pair 10 % below and 5 % above")])
def test_the_report_words_an_anchored_searchs_first_pair(rel, words):
    """The report says which pair an anchored search started from (results.json
    ``search_pair_rel``), not a fixed '5 % either side'."""
    from imsbc_tool.report.html import _environment
    macro = _environment().from_string(
        '{% from "_search.html.j2" import anchor_pair %}{{ anchor_pair(rel) }}')
    assert macro.render(rel=rel) == words
