"""Every CLI path once, tiny, end to end; bad input exits 2 with a message, no traceback."""
import copy
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from imsbc_tool import api, cli
from imsbc_tool.experiments import trade
from imsbc_tool.material import load_material

ACETATE = "materials/cellulose_acetate.yaml"
GLASS = "materials/glass_beads.yaml"


def run_json(capsys, argv, entry=cli.main):
    assert entry(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_collide_json_keys_and_values(capsys):
    out = run_json(capsys, ["collide", ACETATE, "--speed", "0.5", "--json"])
    for key in ("restitution", "restitution_reference", "contact_time_s", "max_overlap_m"):
        assert key in out
    assert out["restitution"] == pytest.approx(out["restitution_reference"], rel=5e-3)


def test_collide_text_shows_simulated_beside_reference(capsys):
    assert cli.main(["collide", ACETATE, "--speed", "1"]) == 0
    text = capsys.readouterr().out
    assert "ODE solve" in text and "restitution" in text


def test_bench_small_json(capsys):
    out = run_json(capsys, ["bench", "--particles", "120", "--steps", "200", "--json"])
    assert set(out) >= {"particles", "steps", "seconds", "particle_steps_per_s", "integrator",
                        "tangential", "dt_s", "contacts_per_particle", "compile_seconds"}
    assert out["particles"] == 120 and out["steps"] == 200
    # a settled bed under gravity: every particle rests on something
    assert out["contacts_per_particle"] >= 1.0


def test_bench_gear_haff_werner(capsys):
    out = run_json(capsys, ["bench", "--particles", "60", "--steps", "50", "--integrator",
                            "gear", "--tangential", "haff_werner", "--json"])
    assert out["integrator"] == "gear" and out["tangential"] == "haff_werner"


def test_check_prints_derived_constants(capsys):
    out = run_json(capsys, ["check", ACETATE, "--json"])
    assert out["mean_mass_kg"] == pytest.approx(1310 * 3.14159265 / 6 * 0.003 ** 3, rel=1e-6)


@pytest.mark.parametrize("argv, fragment", [
    (["collide", "missing.yaml", "--speed", "1"], "missing.yaml"),
    (["collide", ACETATE, "--speed", "-1"], "positive"),
    (["collide", ACETATE, "--speed", "nan"], "positive"),
    (["collide", ACETATE], "--speed"),
    (["bench", "--particles", "0"], "positive"),
    (["bench", "--integrator", "euler"], "invalid choice"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_exits_2_with_message(capsys, argv, fragment):
    with pytest.raises(SystemExit) as exc:
        code = cli.main(argv)
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert fragment in err


def test_bad_material_file_in_a_subprocess(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(ACETATE).read().replace("poisson_ratio: 0.28", "poisson_ratio: 0.7"))
    proc = subprocess.run([sys.executable, "-m", "imsbc_tool", "collide", str(bad),
                           "--speed", "1"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "bad.yaml" in proc.stderr and "particle.poisson_ratio" in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("angle, band", [(30.0, "le30"), (30.01, "30to35"), (35.0, "30to35"),
                                         (35.01, "gt35")])
def test_classify_json(capsys, angle, band):
    out = run_json(capsys, ["classify", str(angle), "--beam-m", "32", "--json"])
    assert out["band"] == band
    assert set(out) >= {"band", "borderline", "provision", "dh_limit_m"}
    assert out["dh_limit_m"] == {"le30": None, "30to35": 1.5, "gt35": 2.0}[band]


def test_classify_out_of_range_exits_2(capsys):
    assert cli.main(["classify", "95"]) == 2
    assert "95" in capsys.readouterr().err


# Every command that reads a material file, against every kind of malformed file: exit 2,
# a message naming the file and the key or line, no traceback, in well under a second.
GOOD = open(ACETATE).read()
MALFORMED = {
    "wrong type": (GOOD.replace("density_kg_per_m3: 1310", "density_kg_per_m3: [1310]"),
                   "particle.density_kg_per_m3"),
    "unknown key": (GOOD.replace("  friction: 0.25", "  friction: 0.25\n  stickiness: 1"),
                    "contact.stickiness: unknown key"),
    "out of range": (GOOD.replace("restitution: 0.87", "restitution: 1.5"), "contact.restitution"),
    "NaN": (GOOD.replace("poisson_ratio: 0.28", "poisson_ratio: .nan"), "particle.poisson_ratio"),
    "empty": ("", "empty file"),
    "not a mapping": ("- 1\n- 2\n", "top level"),
    "YAML syntax error": ("schema_version: 1\nparticle: [1, 2\n", "invalid YAML"),
    "anchor bomb": ("a: &a [1,1,1,1,1,1,1,1,1]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\n"
                    "c: [*b,*b,*b,*b,*b,*b,*b,*b,*b]\n", "aliases"),
    "python tag": ('!!python/object/apply:os.system ["echo hi"]\n', "python/object/apply"),
}
COMMANDS = {
    "collide": lambda p: cli.main(["collide", p, "--speed", "1"]),
    "check": lambda p: cli.main(["check", p]),
    "assess": lambda p: cli.assess_main([p, "--out", str(Path(p).parent / "out")]),
    "trade": lambda p: cli.main(["trade", p, "--out", str(Path(p).parent / "trade")]),
}


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("kind", list(MALFORMED))
def test_every_command_rejects_every_malformed_file(tmp_path, capsys, command, kind):
    text, fragment = MALFORMED[kind]
    path = tmp_path / "m.yaml"
    path.write_text(text)
    start = time.perf_counter()
    code = COMMANDS[command](str(path))
    assert time.perf_counter() - start < 2.0
    err = capsys.readouterr().err
    assert code == 2, err
    assert str(path) in err and fragment in err and "Traceback" not in err
    assert not (tmp_path / "out").exists() and not (tmp_path / "trade").exists()


@pytest.mark.physics
def test_sigterm_to_the_main_process_does_not_wait_for_a_long_filling(tmp_path):
    """SIGTERM to the main process alone, while a worker runs a slow filling (0.1 deg/s:
    over a minute): after the grace period (shortened to 1 s here) the workers are ended,
    so the run exits 130 within seconds instead of finishing the filling."""
    import os
    import signal
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-c",
                             "import sys; import imsbc_tool.experiments.assessment as a; "
                             "a.INTERRUPT_WAIT_S = 1.0; from imsbc_tool.cli import assess_main; "
                             "sys.exit(assess_main(sys.argv[1:]))",
                             GLASS, "--tests", "tilt", "--fidelity", "quick", "--fillings", "1",
                             "--rate-deg-per-s", "0.1", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    # the filling saves its state once the box is filled: from then on it is running
    # (a fixed wait raced the kernels' compilation on a cold cache)
    t0 = time.monotonic()
    while not any((out / ".checkpoint").rglob("*.pkl")) and time.monotonic() - t0 < 180.0:
        assert proc.poll() is None, proc.communicate()[1]
        time.sleep(0.2)
    assert any((out / ".checkpoint").rglob("*.pkl")), "the filling never started"
    time.sleep(1.0)
    os.kill(proc.pid, signal.SIGTERM)
    t0 = time.monotonic()
    stdout, stderr = proc.communicate(timeout=240)
    waited = time.monotonic() - t0
    assert proc.returncode == 130, stderr
    assert waited < 20.0, f"the run went on for {waited:.0f} s after SIGTERM"
    assert json.loads((out / "results.json").read_text())["interrupted"] is True


def test_sigterm_stops_assess_like_ctrl_c(tmp_path):
    """SIGTERM to the run's process group (how a scheduler or a timeout stops a job) during
    a run: exit 130, and results.json is written and marked interrupted, with a message
    pointing at --resume."""
    import os
    import signal
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-c",
                             "import sys; from imsbc_tool.cli import assess_main; "
                             "sys.exit(assess_main(sys.argv[1:]))",
                             GLASS, "--tests", "tilt,heave", "--fidelity", "quick",
                             "--fillings", "1", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    time.sleep(8.0)
    os.killpg(proc.pid, signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=240)
    assert proc.returncode == 130, stderr
    res = json.loads((out / "results.json").read_text())
    assert res["interrupted"] is True
    assert "--resume" in stdout and "Traceback" not in stderr


# --- a task that fails while others run (issue 18) --------------------------------------
SCRIPTED = str(Path(__file__).resolve().parent / "scripted_assess.py")


def _running(pid):
    """Whether process ``pid`` exists and is not a zombie (ended, not yet reaped)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def _scripted(script, argv, env=None):
    return subprocess.Popen([sys.executable, SCRIPTED, script, "--"] + argv,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            env=None if env is None else {**os.environ, **env})


def test_a_failed_filling_is_reported_beside_the_others_and_exits_1(tmp_path):
    """Filling seed 0 fails numerically while seeds 1 and 2 run: those two finish and give
    the angle; results.json, the report and stderr give the failed seed, its reason and
    the flag that changes it; exit 1 and no traceback. (The run ending at all is the
    communicate timeout's check, a hang guard with room for a slow machine, not a timing.)"""
    out = tmp_path / "o"
    proc = _scripted("tilt-fails", [GLASS, "--tests", "tilt", "--fidelity", "quick",
                                    "--fillings", "3", "--jobs", "2", "--out", str(out)])
    stdout, stderr = proc.communicate(timeout=600)
    assert proc.returncode == 1, stderr
    assert "Traceback" not in stderr and "Exception ignored" not in stderr
    assert "tilt filling seed 0: scripted failure of filling 0" in stderr
    assert "--fidelity reference" in stderr               # the advice names a real flag
    res = json.loads((out / "results.json").read_text())
    tilt = res["tilt"]
    assert [f["seed"] for f in tilt["fillings"]] == [1, 2]
    assert tilt["failed_fillings"] == [{"seed": 0, "error": "scripted failure of filling 0",
                                        "kind": "overlap"}]
    assert tilt["angle_of_repose_deg"] == pytest.approx(21.5)
    assert res["failures"][0]["seed"] == 0 and res["interrupted"] is False
    assert "FAILED" in stdout and "1 of 3 fillings failed" in stdout
    page = (out / "index.html").read_text()
    assert "1 of 3 fillings failed" in page and "scripted failure of filling 0" in page


def test_a_failed_search_ends_at_once_and_a_signal_at_shutdown_prints_no_traceback(tmp_path):
    """The heave search's run at 0.2 Hz fails at once while its batch's other frequencies
    would run for two minutes each: the run reports the failure and exits 1 without
    letting them run on (each marks its start, with its process id, and its end; one had
    started before the failure, and when the run's last line is out every one that started
    has been ended, its process gone, and none reached its end). A SIGTERM to the process
    group the moment that line is out (the interpreter's shutdown) prints no traceback."""
    import signal
    out = tmp_path / "o"
    marks = tmp_path / "marks"
    marks.mkdir()
    # standard: its sweep's first batch holds 0.2 Hz (quick's anchored search never runs it)
    proc = _scripted("heave-fails", [GLASS, "--tests", "heave", "--fidelity", "standard",
                                     "--jobs", "2", "--out", str(out)],
                     env={"SCRIPTED_MARKS": str(marks)})
    lines, started, alive = [], {}, []
    for line in proc.stdout:                  # the last line names the report
        lines.append(line)
        if "report:" in line:
            started = {m.name: int(m.read_text() or 0) for m in marks.glob("started_*")}
            alive = [name for name, pid in started.items() if _running(pid)]
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            break
    rest, stderr = proc.communicate(timeout=600)
    assert proc.returncode in (1, -signal.SIGTERM), stderr
    assert "Traceback" not in stderr and "Exception ignored" not in stderr
    assert "heave search (bed seed 0): scripted failure at 0.2 Hz" in stderr
    heave = json.loads((out / "results.json").read_text())["heave"]
    assert heave["failed"] is True and heave["critical_frequency_hz"] is None
    assert started, "no other frequency was running: nothing to wait for"
    assert not alive, f"orphaned runs still running when the run was over: {alive}"
    assert not list(marks.glob("finished_*")), "an orphaned run was waited for"


# --- assess at the extremes of its options (moved from test_extremes.py) ----------


@pytest.mark.parametrize("argv, fragment", [
    (["--tests", "heave", "--fill-fraction", "1.5"], "must be within 0.05..0.95"),
    (["--tests", "heave", "--fill-fraction", "0.01"], "must be within 0.05..0.95"),
    (["--tests", "tilt", "--rate-deg-per-s", "nan"], "positive finite"),
    (["--tests", "tilt", "--rate-deg-per-s", "inf"], "positive finite"),
])
def test_cli_extremes_exit_2(argv, fragment, capsys, tmp_path):
    try:
        code = cli.assess_main([GLASS, "--out", str(tmp_path)] + argv)
    except SystemExit as exc:          # argparse's own checks exit from parse_args
        code = exc.code
    assert code == 2
    assert fragment in capsys.readouterr().err


# --- batches and imsbc-tool report (moved from test_report.py) ----------


def test_batch_index_lists_every_material_and_continues_after_a_failure(tmp_path, monkeypatch,
                                                                        capsys, stored_results):
    """assess a.yaml bad.yaml b.yaml: the bad file is reported, the others are assessed, the
    index lists all three, and the exit code says not all succeeded. The assessment itself
    is replaced by a stored result (this tests the batch, not the physics)."""
    from imsbc_tool.experiments import assessment
    good = open("materials/glass_beads.yaml").read()
    (tmp_path / "a.yaml").write_text(good.replace("Glass beads 3 mm", "Alpha beads"))
    (tmp_path / "b.yaml").write_text(good.replace("Glass beads 3 mm", "Beta beads"))
    (tmp_path / "bad.yaml").write_text(good.replace("friction: 0.11", "friction: -1"))

    def stored(material, **kw):
        r = copy.deepcopy(stored_results)
        r["material"] = {**r["material"], "name": material.name, "group": "C",
                         "liable_to_liquefy": False}
        return r, assessment.Outputs()
    monkeypatch.setattr(assessment, "assess", stored)
    out = tmp_path / "reports"
    code = cli.assess_main([str(tmp_path / n) for n in ("a.yaml", "bad.yaml", "b.yaml")]
                           + ["--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err
    assert "bad.yaml: error:" in err and "contact.friction = -1" in err
    index = (out / "index.html").read_text()
    assert "Alpha beads" in index and "Beta beads" in index and "contact.friction" in index
    assert '<a href="a/index.html">' in index and "28 to 35 deg" in index
    assert (out / "a" / "index.html").exists() and (out / "b" / "results.json").exists()
    assert not (out / "bad").exists()


def test_batch_refuses_two_files_with_one_name(tmp_path, capsys):
    for d in ("x", "y"):
        (tmp_path / d).mkdir()
        shutil.copy("materials/glass_beads.yaml", tmp_path / d / "m.yaml")
    code = cli.assess_main([str(tmp_path / "x" / "m.yaml"), str(tmp_path / "y" / "m.yaml")])
    assert code == 2 and "same name" in capsys.readouterr().err


def test_report_command_rerenders(tmp_path, capsys, stored_results):
    (tmp_path / "results.json").write_text(json.dumps(stored_results))
    assert cli.main(["report", str(tmp_path / "results.json")]) == 0
    assert (tmp_path / "index.html").exists()
    assert cli.main(["report", str(tmp_path / "missing.json")]) == 2


def test_report_command_with_several_results_writes_the_index(tmp_path, capsys,
                                                              stored_results):
    for stem, name in (("a", "Material A"), ("b", "Material <B>")):
        (tmp_path / stem).mkdir()
        r = copy.deepcopy(stored_results)
        r["material"]["name"] = name
        (tmp_path / stem / "results.json").write_text(json.dumps(r))
    assert cli.main(["report", str(tmp_path / "a" / "results.json"),
                     str(tmp_path / "b" / "results.json")]) == 0
    index = (tmp_path / "index.html").read_text()
    assert 'href="a/index.html"' in index and 'href="b/index.html"' in index
    assert "Material &lt;B&gt;" in index and "Material <B>" not in index
    assert (tmp_path / "a" / "index.html").exists() and (tmp_path / "b" / "index.html").exists()


@pytest.mark.physics
def test_assess_a_slab_in_3d(tmp_path, monkeypatch):
    """assess --dimension 3 end to end on a small slab (the quick preset at box scale 0.08,
    3 d deep): results.json's fidelity says so, and the filling has an onset; the report
    renders from its front-view snapshots and names the slab among the model's limits."""
    import dataclasses
    from imsbc_tool import fidelity
    monkeypatch.setitem(fidelity.PRESETS, "quick",
                        dataclasses.replace(fidelity.PRESETS["quick"], box_scale=0.08))
    out = tmp_path / "slab"
    assert cli.assess_main([GLASS, "--tests", "tilt", "--fidelity", "quick", "--dimension",
                            "3", "--depth-d", "3", "--fillings", "1", "--rate-deg-per-s",
                            "5", "--jobs", "1", "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    assert (res["fidelity"]["dimension"], res["fidelity"]["depth_d"]) == (3, 3.0)
    (f,) = res["tilt"]["fillings"]
    assert f["onset_angle_deg"] is not None and 0 < f["onset_angle_deg"] <= 60
    assert res["tilt"]["box_depth_m"] == pytest.approx(3 * res["material"]["diameter_mm"] * 1e-3)
    assert res["fidelity"]["side_walls"] is False
    with np.load(out / "tilt_snapshots_0.npz") as snap:          # front view and section
        assert snap["positions_m"].shape[2] == 2 and "section_radii_m" in snap.files
    page = (out / "index.html").read_text()
    assert "A periodic slab" in page and "Two-dimensional" not in page
    assert "the section across the depth at mid-length" in page


# --- checkpoints (moved from test_resume.py) ----------


@pytest.mark.physics
def test_cli_removes_checkpoints_after_a_complete_run(tmp_path):
    out = tmp_path / "o"
    assert cli.assess_main([GLASS, "--tests", "tilt", "--fidelity", "quick", "--fillings", "1",
                            "--rate-deg-per-s", "10", "--out", str(out)]) == 0
    assert not (out / api.CHECKPOINT_FOLDER).exists()
    assert json.loads((out / "results.json").read_text())["interrupted"] is False


# --- assess: the tilting box and the searches (moved from test_tilting_box.py) ----------


@pytest.mark.physics
def test_assess_writes_results_json(tmp_path, capsys):
    out = tmp_path / "glass"
    code = cli.assess_main([GLASS, "--tests", "tilt", "--fidelity", "quick", "--fillings", "2",
                            "--rate-deg-per-s", "5", "--jobs", "2", "--seed", "3",
                            "--beam-m", "32", "--out", str(out)])
    assert code == 0
    res = json.loads((out / "results.json").read_text())
    assert res["schema"] == "imsbc-tool/results/1" and res["seed"] == 3
    assert set(res["material"]) >= {"name", "file", "sha256", "cohesive", "group"}
    assert res["fidelity"]["preset"] == "quick"
    assert (res["fidelity"]["dimension"], res["fidelity"]["depth_d"]) == (2, 0.0)
    tilt = res["tilt"]
    for key in ("rate_deg_per_s", "box_length_m", "box_height_m", "particles", "fillings",
                "angle_of_repose_deg", "std_deg", "ci95_deg", "classification"):
        assert key in tilt
    assert [f["seed"] for f in tilt["fillings"]] == [3, 4]
    for f in tilt["fillings"]:
        assert set(f) >= {"seed", "particles", "onset_angle_deg", "residual_angle_deg",
                          "removed_particles", "runtime_s"}
    angles = [f["onset_angle_deg"] for f in tilt["fillings"]]
    assert tilt["angle_of_repose_deg"] == pytest.approx(np.mean(angles))
    assert tilt["std_deg"] == pytest.approx(np.std(angles, ddof=1))
    lo, hi = tilt["ci95_deg"]
    assert lo <= tilt["angle_of_repose_deg"] <= hi
    assert set(tilt["classification"]) >= {"band", "borderline", "provision", "dh_limit_m"}
    assert (out / "tilt_filling_3.csv").read_text().startswith("time_s,angle_deg,com_x_m")
    # the contact law checked against the ODE solve at the material's reference speed
    assert res["contact_check"]["restitution"] == pytest.approx(0.83, rel=2e-3)
    assert "angle of repose" in capsys.readouterr().out
    # every variable the report reads is in this results.json (no empty interpolation)
    from imsbc_tool.report.html import render_report
    render_report(res, out, strict=True)


def test_cohesive_material_is_out_of_scope(tmp_path, capsys):
    text = open("materials/glass_beads.yaml").read().replace("cohesive: false", "cohesive: true")
    path = tmp_path / "sticky.yaml"
    path.write_text(text)
    assert cli.assess_main([str(path), "--tests", "tilt", "--out", str(tmp_path / "o")]) == 0
    res = json.loads((tmp_path / "o" / "results.json").read_text())
    assert res["tilt"]["in_scope"] is False and "cohesive" in res["tilt"]["reason"]


@pytest.mark.parametrize("argv, fragment", [
    (["--tests", "roll"], "available: tilt, sway, heave"),
    (["--fidelity", "best"], "invalid choice"),
    (["--rate-deg-per-s", "0"], "positive"),
    (["--fillings", "-2"], "at least 1 filling, or 'auto'"),
    (["--fillings", "many"], "neither a number of fillings nor 'auto'"),
    (["--fillings", "auto", "--max-fillings", "2"], "must be within 3..50"),
    (["--fillings", "auto", "--max-fillings", "x"], "is not an integer"),
    (["--fillings", "auto", "--ci-deg", "0"], "positive"),
    (["--fill-fraction", "1.5"], "must be within 0.05..0.95"),
    (["--dimension", "3", "--tests", "heave", "--depth-d", "2"],
     "--depth-d: Fidelity.depth_d = 2.0: a slab's periodic depth must be a number of mean "
     "diameters >= 3"),
    (["--dimension", "4"], "invalid choice: 4"),
    (["--depth-d", "5", "--tests", "tilt"], "--depth-d 5: a depth needs --dimension 3"),
    (["--dimension", "3", "--tests", "tilt", "--depth-d", "2"],
     "--depth-d: Fidelity.depth_d = 2.0: a slab's periodic depth must be a number of mean "
     "diameters >= 3"),
    (["--dimension", "3", "--tests", "tilt", "--depth-d", "0"], "positive"),
    (["--dimension", "3", "--tests", "tilt", "--animate"], "--vtk and --animate"),
])
def test_assess_bad_options_exit_2(capsys, argv, fragment):
    try:
        code = cli.assess_main([GLASS] + argv)
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    assert fragment in capsys.readouterr().err


@pytest.mark.physics
def test_assess_heave_section(tmp_path, monkeypatch):
    """sway/heave through assess, on a coarse, cheap search (2 coarse frequencies, either
    side of the theory's 1.576 Hz, and a 1 Hz tolerance, so the pair is the bracket): the
    keys, the theory frequency, a bracket around Gamma = 1, the seed-figure traces."""
    from imsbc_tool.experiments import assessment
    orig = assessment.critical_frequency_search

    def cheap(*args, **kw):
        return orig(*args, **kw, f_min_hz=1.0, f_max_hz=2.0, coarse_hz=(1.0, 2.0),
                    tolerance_hz=1.0)
    monkeypatch.setattr(assessment, "critical_frequency_search", cheap)
    out = tmp_path / "heave"
    assert cli.assess_main([GLASS, "--tests", "heave", "--fidelity", "quick", "--jobs", "2",
                            "--tank-length-d", "64", "--fill-fraction", "0.3",
                            "--out", str(out)]) == 0
    heave = json.loads((out / "results.json").read_text())["heave"]
    for key in ("amplitude_m", "fill_fraction", "particles", "critical_frequency_hz",
                "critical_gamma", "threshold_d", "tolerance_hz", "sweep", "theory_frequency_hz"):
        assert key in heave
    assert heave["theory_frequency_hz"] == pytest.approx(1.5760, abs=1e-3)
    lo, hi = heave["bracket_hz"]
    assert lo < 1.1 * heave["theory_frequency_hz"] and hi > heave["theory_frequency_hz"]
    assert all(set(p) >= {"frequency_hz", "response_d", "response_vertical_d"}
               for p in heave["sweep"])
    assert (out / "heave_1hz.csv").exists() and (out / "heave_2hz.csv").exists()
    from imsbc_tool.report.html import render_report     # every variable read is there
    render_report(json.loads((out / "results.json").read_text()), out, strict=True)


@pytest.mark.physics
def test_anchored_heave_search_brackets_take_off_from_two_runs(tmp_path):
    """Quick's anchored heave search: the pair Gamma = 1 and one final bracket (quick's
    0.06 Hz) above it brackets the bed's take-off in one batch of two runs (the bed stays
    on the floor at Gamma = 1, as the single inelastic mass does; it has taken off at
    Gamma = 1.08), and is the final bracket: no further run, no seed-figure frequency,
    and the report renders with every variable it reads (no trace figure)."""
    from imsbc_tool import api
    from imsbc_tool.fidelity import get_preset
    quick = get_preset("quick")
    assert quick.search == "anchored" and quick.heave_pair_rel is None
    a = api.assess(GLASS, tests=["heave"], fidelity="quick", jobs=2, fill_fraction=0.4)
    heave = a.results["heave"]
    f_1 = heave["theory_frequency_hz"]
    f_up = f_1 + quick.search_tolerance_hz
    assert heave["search"] == "anchored" and heave["search_anchor_hz"] == pytest.approx(f_1)
    assert heave["search_anchor_gamma"] == pytest.approx(1.0)
    assert heave["search_pair_rel"] == pytest.approx([0.0, quick.search_tolerance_hz / f_1])
    assert [p["frequency_hz"] for p in heave["sweep"]] == pytest.approx([f_1, f_up])
    low, high = heave["sweep"]
    assert low["response_vertical_d"] <= 0.1 < high["response_vertical_d"]
    assert heave["bracket_hz"] == pytest.approx([f_1, f_up])
    out = tmp_path / "anchored"
    a.save(out)
    assert (out / "index.html").exists() and not list(out.glob("heave_*hz.csv"))
    from imsbc_tool.report.html import render_report
    render_report(json.loads((out / "results.json").read_text()), out, strict=True)


# --- imsbc-tool trade (the assessment replaced by the stand-in) (moved from test_trade.py) ----------


def test_cli_writes_json_page_and_figure(tmp_path, stand_in, capsys):
    out = tmp_path / "t"
    assert cli.main(["trade", GLASS, "--tests", "tilt,heave", "--presets", "quick,standard",
                     "--out", str(out)]) == 0
    t = json.loads((out / "trade.json").read_text())
    assert [r["label"] for r in t["rows"]] == ["quick", "standard"]
    assert (out / "trade.html").exists() and (out / "fig_trade.png").exists()
    assert "quick" in capsys.readouterr().out


def test_cli_vary_repeats_for_several_knobs(tmp_path, stand_in):
    """Two --vary options give rows of both knobs; pretilt_until_deg=0 (the test rate
    throughout) is a valid value, and reaches the row's fidelity."""
    out = tmp_path / "t"
    assert cli.main(["trade", GLASS, "--tests", "tilt", "--presets", "standard",
                     "--vary", "rayleigh_fraction=0.4", "--vary", "pretilt_until_deg=0",
                     "--out", str(out)]) == 0
    t = json.loads((out / "trade.json").read_text())
    assert [r["label"] for r in t["rows"]] == ["standard", "rayleigh_fraction=0.4",
                                              "pretilt_until_deg=0"]
    assert stand_in.calls[-1] == "standard+pretilt_until_deg=0"
    fid, _, _ = trade.realise(trade.knob_variant("pretilt_until_deg", 0, "standard"),
                              load_material(GLASS), 0.3)
    assert fid.pretilt_until_deg == 0.0 and fid.overlap_bound == 0.005


@pytest.mark.parametrize("argv, fragment", [
    (["--vary", "pretilt_until_deg=-1"], "must be a number >= 0"),
    (["--vary", ""], "write KNOB=v1,v2"),
    (["--vary", "colour=1"], "unknown knob"),
    (["--vary", "dt_fraction=fast"], "is not a float"),
    (["--vary", "dt_fraction=-1"], "must be a positive number"),
    (["--vary", "integrator=euler"], "is not one of verlet, gear"),
    (["--vary", "sway_pair_rel=1.5"], "must be below 1"),
    (["--vary", "heave_pair_rel=1.0"], "must be below 1"),
    (["--vary", "search_tolerance_hz=0"], "must be a positive number"),
    (["--presets", "best"], "not a preset"),
    (["--reference", "box_scale=x"], "is not a float"),
])
def test_bad_options_exit_2(argv, fragment, capsys, stand_in):
    assert cli.main(["trade", GLASS] + argv) == 2
    assert fragment in capsys.readouterr().err
    assert stand_in.calls == []


# --- imsbc-tool grain-moment (was test_grain_cli.py): JSON keys, closed forms, exit codes
ROOT = Path(__file__).resolve().parent.parent
PANAMAX = str(ROOT / "holds" / "panamax.yaml")
KEYS = {"assumed_shift_deg", "transverse_moment_m4_per_m", "factor", "vhm_m4_per_m"}


def box_hold(tmp_path, b=10.0, d=8.0, void=None, length=None):
    text = f"schema_version: 1\nname: Box {b} x {d}\nbreadth_m: {b}\ndepth_m: {d}\n"
    if void is not None:
        text += f"filled_void_depth_m: {void}\n"
    if length is not None:
        text += f"length_m: {length}\n"
    path = tmp_path / "box.yaml"
    path.write_text(text)
    return str(path)




def test_partly_filled_box_matches_the_closed_form(capsys, tmp_path):
    out = run_json(capsys, ["grain-moment", box_hold(tmp_path, length=20.0), "--fill", "4",
                            "--json"])
    assert KEYS <= set(out)
    expected = 10.0 ** 3 * math.tan(math.radians(25.0)) / 12
    assert out["assumed_shift_deg"] == 25.0 and out["factor"] == 1.12
    assert out["transverse_moment_m4_per_m"] == pytest.approx(expected, rel=1e-12)
    assert out["vhm_m4_per_m"] == pytest.approx(1.12 * expected, rel=1e-12)
    assert out["vhm_m4"] == pytest.approx(20.0 * 1.12 * expected, rel=1e-12)
    assert out["fill"] == "partly_filled" and out["fill_height_m"] == 4.0


@pytest.mark.parametrize("vcg, factor", [([], 1.0), (["--vcg", "actual"], 1.06)])
def test_filled_box_matches_the_void_triangle(capsys, tmp_path, vcg, factor):
    b, v = 10.0, 0.2
    out = run_json(capsys, ["grain-moment", box_hold(tmp_path, b=b, void=v), "--json"] + vcg)
    leg = math.sqrt(2 * v * b / math.tan(math.radians(15.0)))
    expected = v * b * (b / 2 - leg / 3)
    assert out["assumed_shift_deg"] == 15.0 and out["factor"] == factor
    assert out["transverse_moment_m4_per_m"] == pytest.approx(expected, rel=1e-12)
    assert out["vhm_m4_per_m"] == pytest.approx(factor * expected, rel=1e-12)
    assert out["vhm_m4"] is None                               # no hold length given


def test_text_output_names_angle_moment_factor_and_vhm(capsys):
    assert cli.main(["grain-moment", PANAMAX, "--fill", "9"]) == 0
    text = capsys.readouterr().out
    for words in ("25 deg", "transverse moment", "factor", "1.12", "VHM", "m^4/m"):
        assert words in text


def test_bundled_holds_run(capsys):
    for name in ("seed_tank", "handysize", "panamax"):
        out = run_json(capsys, ["grain-moment", str(ROOT / "holds" / f"{name}.yaml"),
                                "--json"])
        assert out["transverse_moment_m4_per_m"] > 0 and out["fill"] == "filled"


@pytest.mark.parametrize("argv, words", [
    (["grain-moment", "no/such/hold.yaml"], "cannot read hold file"),
    (["grain-moment", PANAMAX, "--fill", "abc"], "neither 'filled' nor a fill height"),
    (["grain-moment", PANAMAX, "--fill", "nan"], "finite"),
    (["grain-moment", PANAMAX, "--fill", "25"], "at or above the top of the section"),
    (["grain-moment", PANAMAX, "--fill", "19.3"], "at or above the top of the section"),
    (["grain-moment", PANAMAX, "--fill", "0"], "above the inner bottom"),
    (["grain-moment", PANAMAX, "--fill=-2"], "above the inner bottom"),
    (["grain-moment", PANAMAX, "--vcg", "middle"], "invalid choice"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, words):
    try:
        code = cli.main(argv)
    except SystemExit as exc:          # argparse errors leave through parser.exit
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and words in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_bad_hold_file_exits_2(capsys, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("schema_version: 1\nname: x\nbreadth_m: 10\ndepth_m: 5\nbeam_m: 3\n")
    assert cli.main(["grain-moment", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "beam_m: unknown key" in err


def test_a_fill_that_leaves_no_room_for_the_default_void_exits_2(capsys, tmp_path):
    """A 10 cm box 'filled' with the Code's 150 mm void cannot be: a clear error."""
    assert cli.main(["grain-moment", box_hold(tmp_path, b=0.2, d=0.1)]) == 2
    assert "void_depth_m = 0.15" in capsys.readouterr().err


def test_no_traceback_from_the_installed_entry_point():
    r = subprocess.run([sys.executable, "-m", "imsbc_tool", "grain-moment", PANAMAX,
                        "--fill", "30"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.startswith("error: ") and "30" in r.stderr


# --- imsbc-tool calibrate: bad flags -------------------------------------------------
@pytest.mark.parametrize("argv, fragment", [
    (["--angle-deg", "95"], "must be an angle in (0, 90) deg"),
    (["--angle-deg", "30", "--angle-std-deg", "-1"], "must be >= 0"),
    (["--angle-deg", "30", "--knob", "contact.colour"], "invalid choice"),
    (["--angle-deg", "30", "--range", "0.5"], "write LO,HI"),
    (["--angle-deg", "30", "--range", "0.5,0.1"], "0 <= LO < HI"),
    (["--angle-deg", "30", "--range", "0.1,0.5", "--range", "0.1,0.2"], "one --range per --knob"),
    (["--angle-deg", "30", "--knob", "contact.friction", "--knob", "contact.friction"],
     "two different ones"),
    (["--angle-deg", "30", "--dimension", "3"], "calibrate runs the 2D box only"),
    (["--angle-deg", "30", "--budget-fillings", "0"], "positive"),
    (["--angle-deg", "30", "--fidelity", "best"], "invalid choice"),
])
def test_bad_calibrate_flags_exit_2(argv, fragment, capsys, tmp_path):
    try:
        code = cli.main(["calibrate", GLASS, "--out", str(tmp_path)] + argv)
    except SystemExit as exc:          # argparse's own checks exit from parse_args
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err


def test_a_bad_job_file_exits_2(tmp_path, capsys):
    """--job: unknown keys and non-strings are bad input, named with the file."""
    job = tmp_path / "job.yaml"
    job.write_text("client: Shipper\nship: MV X\n")
    assert cli.assess_main([GLASS, "--tests", "tilt", "--job", str(job),
                            "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "job.yaml: ship: unknown key" in err and "Traceback" not in err


# --- --executor dask ------------------------------------------------------------------
def test_dask_without_a_scheduler_exits_2(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    assert cli.assess_main([GLASS, "--tests", "tilt", "--executor", "dask",
                            "--out", str(tmp_path)]) == 2
    assert "needs a scheduler: --scheduler ADDRESS" in capsys.readouterr().err


@pytest.mark.physics
def test_assess_on_a_dask_cluster_through_the_environment(tmp_path, cluster, monkeypatch):
    """DASK_SCHEDULER_ADDRESS is honoured: a quick filling runs on the cluster and the
    report is written as with the process pool."""
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", cluster.scheduler.address)
    out = tmp_path / "o"
    assert cli.assess_main([GLASS, "--tests", "tilt", "--fidelity", "quick", "--fillings",
                            "1", "--rate-deg-per-s", "5", "--executor", "dask",
                            "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    assert len(res["tilt"]["fillings"]) == 1 and (out / "index.html").exists()
