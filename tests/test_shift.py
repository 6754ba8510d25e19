"""Cargo shift in a hold (issue 14): the pour into a polygonal section, the fill, the
physics bar (a slow small roll leaves the cargo where it was; a large heel shifts it), the
heeling moments against hand computations, and the command's bad input."""
import json
import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.path import Path as MplPath

from imsbc_tool.cli import main
from imsbc_tool.experiments import shift as S
from imsbc_tool.fidelity import get_preset
from imsbc_tool.holds import Hold, load_hold
from imsbc_tool.material import load_material
from imsbc_tool.regulation import grain
from imsbc_tool.scenes.hold import hold_container
from imsbc_tool.scenes.motions import Roll
from imsbc_tool.scenes.packing import deposit_lattice, inside_polygon

ROOT = Path(__file__).resolve().parent.parent
GLASS = ROOT / "materials" / "glass_beads.yaml"
D = 3e-3


def _panamax_container():
    return hold_container(load_hold(ROOT / "holds" / "panamax.yaml"), D)


def test_inside_polygon_agrees_with_matplotlib_on_the_panamax_section():
    poly = _panamax_container().polygon_m
    rng = np.random.default_rng(1)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    pts = lo + (hi - lo) * rng.uniform(-0.1, 1.1, size=(3000, 2))
    ref = MplPath(poly).contains_points(pts)
    mine = np.array([inside_polygon(poly, x, y, 0.0) for x, y in pts])
    assert np.array_equal(mine, ref)
    # with a clearance, a point is inside only where its distance to every edge is enough
    a, b = poly, np.roll(poly, -1, axis=0)
    for x, y in pts[ref][:200]:
        ab = b - a
        t = np.clip(((x - a[:, 0]) * ab[:, 0] + (y - a[:, 1]) * ab[:, 1]) / (ab ** 2).sum(1), 0, 1)
        dist = np.hypot(a[:, 0] + t * ab[:, 0] - x, a[:, 1] + t * ab[:, 1] - y).min()
        assert inside_polygon(poly, x, y, 1e-3) == (dist >= 1e-3)


def test_the_pour_lays_every_grain_inside_the_section_and_clear_of_its_walls():
    c = _panamax_container()
    walls = c.walls()
    rng = np.random.default_rng(0)
    radii = np.full(4000, 0.5 * D)              # more than the section holds
    pos = deposit_lattice(radii, c.polygon_m[:, 0].min() + 1e-3, c.polygon_m[:, 0].max() - 1e-3,
                          c.polygon_m[:, 1].min(), rng=rng,
                          obstacles=(walls.particle_positions_m, walls.particle_radii_m),
                          inside=lambda x, y, r: inside_polygon(c.polygon_m, x, y, 0.0))
    assert 0 < len(pos) < len(radii)            # the section filled up to its top and stopped
    assert MplPath(c.polygon_m).contains_points(pos).all()
    gap_walls = (np.linalg.norm(pos[:, None] - walls.particle_positions_m[None], axis=-1)
                 - 0.5 * D - walls.particle_radii_m[None])
    assert gap_walls.min() >= 0.0
    pair = np.linalg.norm(pos[:, None] - pos[None], axis=-1) + np.eye(len(pos))
    assert pair.min() >= D                      # no two grains overlap
    # both hoppers hold grains: some lie below the hopper's top, out beyond the floor
    floor_half = 0.5 * c.scale * (32.24 - 2 * 5.5)
    hopper_top = c.polygon_m[:, 1].min() + c.scale * 5.5
    low = pos[:, 1] < hopper_top
    assert (pos[low, 0] > floor_half).any() and (pos[low, 0] < -floor_half).any()


def test_without_obstacles_or_inside_the_pour_is_unchanged_in_shape():
    radii = np.full(30, 0.5 * D)
    pos = deposit_lattice(radii, 0.0, 0.05, 0.0, rng=np.random.default_rng(3))
    assert pos.shape == (30, 2)
    with pytest.raises(ValueError, match="2D pour"):
        deposit_lattice(radii, 0.0, 0.05, 0.0, depth_m=0.02,
                        inside=lambda x, y, r: True)


def test_fill_level_and_its_bad_values():
    hold = load_hold(ROOT / "holds" / "panamax.yaml")
    assert S.fill_level_m(hold, 12.0) == ("partly_filled", 12.0)
    kind, level = S.fill_level_m(hold, "filled")
    assert kind == "filled" and level == pytest.approx(hold.top_m - hold.filled_void_m)
    for bad in (0.0, -1.0, hold.top_m, 1e9, float("nan"), "full", True):
        with pytest.raises(ValueError, match="fill"):
            S.fill_level_m(hold, bad)


def test_a_bed_too_shallow_in_grains_is_refused():
    hold = load_hold(ROOT / "holds" / "panamax.yaml")
    with pytest.raises(ValueError, match="mean diameters above the floor"):
        S.prepared_section(load_material(GLASS), get_preset("quick"), hold, 1.0)


def test_heeling_moments_against_a_hand_computation():
    """A box hold (no tanks, no hatch) partly filled: the Code's moment is B^3 tan(25)/12 x
    1.12 per metre (the shifted surface reaches neither floor nor deck), and the simulated
    one rho g A |dx| / scale with A = B H."""
    material = load_material(GLASS)
    hold = Hold(name="box", breadth_m=20.0, depth_m=20.0)
    section = S.prepared_section(material, get_preset("quick"), hold, 10.0, scale=0.005)
    out = S.heeling_moments(material, hold, section, -2e-3)
    rho = material.density_kg_per_m3 * 0.64
    assert out["bulk_density_kg_per_m3"] == pytest.approx(rho)
    assert out["cargo_area_m2"] == pytest.approx(200.0)
    assert out["heeling_moment_n_m_per_m"] == pytest.approx(rho * 9.80665 * 200.0 * 2e-3 / 0.005)
    code = 20.0 ** 3 * math.tan(math.radians(25.0)) / 12.0
    assert out["grain_code"]["vhm_m4_per_m"] == pytest.approx(code * 1.12, rel=1e-6)
    assert out["grain_code"]["ratio"] == pytest.approx(
        out["heeling_moment_n_m_per_m"] / (code * 1.12 * rho * 9.80665), rel=1e-6)


@pytest.mark.physics
@pytest.mark.parametrize("fill", [12.0, "filled"])
def test_the_panamax_section_fills_to_its_level_with_both_hoppers(fill):
    """Partly filled to 12 m, and filled (the hatch too: the loose pour, capped by the
    hatch cover, settles down and is topped up)."""
    material = load_material(GLASS)
    hold = load_hold(ROOT / "holds" / "panamax.yaml")
    section = S.prepared_section(material, get_preset("quick"), hold, fill)
    packing = S.fill_hold(material, get_preset("quick"), section, seed=0)
    pos, rad = packing.positions_m, packing.radii_m
    poly = section.container.polygon_m
    assert MplPath(poly).contains_points(pos).all()
    top = pos[:, 1] + rad
    assert abs(top.max() - section.level_frame_m) < 2.0 * D
    # the bed's area at the random close packing of discs, within 10 %
    area = grain.area_below_line_m2(poly, 0.0, section.level_frame_m)
    assert np.pi * (rad ** 2).sum() / area == pytest.approx(0.84, rel=0.1)
    floor_half = 0.5 * section.container.scale * (32.24 - 2 * 5.5)
    low = pos[:, 1] < poly[:, 1].min() + section.container.scale * 5.5
    assert (pos[low, 0] > floor_half).any() and (pos[low, 0] < -floor_half).any()


def _small_hold():
    """A 96 x 40 mm tank (scale 1), half filled: about 170 beads of 3 mm."""
    return Hold(name="small tank", breadth_m=0.096, depth_m=0.040, roll_axis_height_m=0.02,
                filled_void_depth_m=0.003)


@pytest.mark.physics
def test_a_slow_small_roll_leaves_the_cargo_and_a_large_roll_shifts_it():
    """The issue's bar: glass beads (angle of repose about 25 deg in the quick box) rolled
    5 deg stay within 0.1 d; heeled 40 deg (half a roll period: over and back) they slide
    to the low side and stay there, more than 1 d; rolled 30 deg for 2 periods they are
    left more than 1 d off centre."""
    material = load_material(GLASS)
    fid = get_preset("quick")
    section = S.prepared_section(material, fid, _small_hold(), 0.020)
    packing = S.fill_hold(material, fid, section, seed=0)
    small = Roll(amplitude_deg=5.0, period_s=2.0, cycles=2.0, ramp_cycles=0.5)
    run = S.run_shift(material, fid, section, small.hold_kinematics(section.container), 0,
                      packing=packing)
    assert abs(run.permanent_shift_d) < 0.1
    assert run.roll_range_deg[1] == pytest.approx(5.0, abs=0.05)
    heel = Roll(amplitude_deg=40.0, period_s=4.0, cycles=0.5, ramp_cycles=0.25)
    run = S.run_shift(material, fid, section, heel.hold_kinematics(section.container), 0,
                      packing=packing)
    assert run.roll_range_deg[1] == pytest.approx(40.0, abs=0.5)
    # a positive roll lifts starboard (+x): the cargo slides to port, -x
    assert run.permanent_shift_d < -1.0
    assert run.final_surface_angle_deg is None or run.final_surface_angle_deg < 0.0
    # a symmetric roll well above the angle of repose: the bed slides both ways, and is
    # left shifted (measured at seeds 0 and 1: 2 cycles, +5.6 and +5.2 d; 4 cycles, -3.8
    # and -3.7 d; 4 cycles of 20 deg: -3.2, -2.6 d; of 10 deg: +0.03, +0.002 d)
    roll = Roll(amplitude_deg=30.0, period_s=2.0, cycles=2.0, ramp_cycles=0.5)
    run = S.run_shift(material, fid, section, roll.hold_kinematics(section.container), 0,
                      packing=packing)
    assert abs(run.permanent_shift_d) > 1.0


def test_the_shift_command_refuses_bad_input(tmp_path, capsys):
    hold = str(ROOT / "holds" / "panamax.yaml")
    cases = [
        ([str(GLASS), "--hold", hold, "--roll-deg", "20"], "--roll-period-s"),
        ([str(GLASS), "--hold", hold, "--roll-deg", "20", "--roll-period-s", "14",
          "--fill", "99"], "fill"),
        ([str(GLASS), "--hold", str(tmp_path / "none.yaml"), "--roll-deg", "20",
          "--roll-period-s", "14"], "none.yaml"),
        ([str(GLASS), "--hold", hold, "--motion", str(ROOT / "motions" / "panamax_synthetic.csv"),
          "--search", "roll-amplitude"], "roll"),
    ]
    for argv, needle in cases:
        assert main(["shift", *argv, "--out", str(tmp_path / "out")]) == 2
        err = capsys.readouterr().err
        assert needle in err and "Traceback" not in err


@pytest.mark.physics
def test_the_shift_command_writes_a_complete_report(tmp_path, capsys):
    """End to end on the small tank: results.json with the issue's keys, and a report that
    renders with every variable it reads present (StrictUndefined)."""
    import yaml
    hold_file = tmp_path / "small.yaml"
    hold_file.write_text(yaml.safe_dump({"schema_version": 1, "name": "small tank",
                                         "breadth_m": 0.096, "depth_m": 0.040,
                                         "roll_axis_height_m": 0.02,
                                         "filled_void_depth_m": 0.003}))
    out = tmp_path / "shift"
    code = main(["shift", str(GLASS), "--hold", str(hold_file), "--roll-deg", "10",
                 "--roll-period-s", "1.5", "--cycles", "2", "--fill", "0.02",
                 "--fidelity", "quick", "--fillings", "2", "--jobs", "2", "--out", str(out),
                 "--json"])
    assert code == 0
    printed = json.loads(capsys.readouterr().out)
    results = json.loads((out / "results.json").read_text())
    s = results["shift"]
    assert printed["permanent_shift_d"] == s["permanent_shift_d"]
    for key in ("permanent_shift_m", "permanent_shift_d", "final_surface_angle_deg",
                "heeling_moment_n_m_per_m"):
        assert key in s
    for key in ("assumed_shift_deg", "vhm_m4_per_m", "heeling_moment_n_m_per_m", "ratio"):
        assert key in s["grain_code"]
    assert s["fillings"] == 2 and len(s["runs"]) == 2
    assert s["grain_code"]["assumed_shift_deg"] == 25.0
    from imsbc_tool.report.shift import render_shift_report
    render_shift_report(results, out, strict=True)
    html = (out / "index.html").read_text()
    import re
    assert not re.search(r"\bnan\b|\binf\b", html, re.IGNORECASE)
    for png in ("fig_shift_traces.png", "fig_shift_snapshots.png", "fig_shift_grain_code.png"):
        assert (out / png).exists()
    # the surface angle over time, fitted where the bed allows, every 0.05 s
    import pandas as pd
    surface = pd.read_csv(out / "shift_surface_0.csv")
    assert len(surface) > 10 and np.isfinite(surface["surface_angle_deg"]).all()
    assert np.all(np.diff(surface["time_s"]) >= 0.05 - 1e-9)


def _coupled_case():
    """Glass beads half-filling the small tank as the hold of the example Panamax ship,
    rolled by one short train of beam waves (2 s natural period, so the run is short)."""
    import dataclasses
    from imsbc_tool.ship_roll import BeamWaves
    from imsbc_tool.ships import load_ship
    ship = dataclasses.replace(load_ship(ROOT / "ships" / "panamax.yaml"), roll_period_s=2.0)
    material = load_material(GLASS)
    fid = get_preset("quick")
    section = S.prepared_section(material, fid, _small_hold(), 0.020, scale=1.0)
    waves = BeamWaves(height_m=0.3, period_s=2.0, cycles=2.0)
    return material, fid, section, ship, waves


@pytest.mark.physics
def test_the_coupled_roll_is_the_ship_s_equation_with_the_cargo_s_arms_fed_back():
    """The ship's roll recorded in a coupled run equals scipy's solve_ivp of the same
    equation of motion, re-integrated chunk by chunk with the cargo arm each chunk was
    given (the arm recorded at the end of the chunk before), within 0.01 deg; and the arm
    recorded is the one the cargo's mass-centre shift gives."""
    from scipy.integrate import solve_ivp
    from imsbc_tool.ship_roll import ShipRoll, cargo_heeling_arm_m
    material, fid, section, ship, waves = _coupled_case()
    cargo_kg = 0.2 * ship.displacement_kg          # a heavy cargo: the arms matter
    run, summary = S.run_coupled(material, fid, section, ship, waves, 0, cargo_kg)
    tr = run.trace
    model = ShipRoll(ship, waves)
    root = math.sqrt(section.container.scale)
    t_ship = tr["time_s"] / root
    arms = tr["cargo_arm_m"]
    y = np.array([0.0, 0.0])
    for k in range(1, len(t_ship)):
        t0 = (k - 1) * model.chunk_s
        sol = solve_ivp(lambda t, z: [z[1], model.acceleration(t, z[0], z[1], arms[k - 1])],
                        (t0, t0 + model.chunk_s), y, method="DOP853", rtol=1e-11, atol=1e-13)
        y = sol.y[:, -1]
        assert math.degrees(y[0]) == pytest.approx(tr["roll_deg"][k], abs=0.01)
    # the last arm from the mass centre's shift at the last roll angle
    dx = (tr["com_x_m"][-1] - tr["com_x_m"][0]) / section.container.scale
    dy = (tr["com_y_m"][-1] - tr["com_y_m"][0]) / section.container.scale
    assert arms[-1] == pytest.approx(cargo_heeling_arm_m(
        dx, dy, math.radians(tr["roll_deg"][-1]), cargo_kg, ship.displacement_kg), rel=1e-9)
    assert summary.max_roll_deg == pytest.approx(np.abs(tr["roll_deg"]).max(), abs=0.5)
    assert summary.max_roll_deg > 1.0              # the waves did roll the ship


def test_a_resumed_shift_reuses_the_finished_fillings(tmp_path, monkeypatch):
    """Fillings kept in the checkpoints are read back, not run again (a thread pool, so the
    patched run_shift is the one the tasks call), and give the same numbers."""
    from concurrent.futures import ThreadPoolExecutor
    from imsbc_tool.storage import Checkpoints
    material = load_material(GLASS)
    hold = _small_hold()
    motion = Roll(amplitude_deg=5.0, period_s=1.0, cycles=1.0, ramp_cycles=0.25)
    calls = []
    fake = S.ShiftRun(seed=0, particles=1, com_start_m=(0.0, 0.0), com_end_m=(1e-4, 0.0),
                      permanent_shift_m=(1e-4, 0.0), permanent_shift_d=1e-4 / D,
                      final_surface_angle_deg=0.5, roll_range_deg=(-5.0, 5.0), runtime_s=0.0)

    def counted(material, fidelity, section, kinematics, seed, packing=None):
        calls.append(seed)
        return fake
    monkeypatch.setattr(S, "run_shift", counted)
    with ThreadPoolExecutor(1) as pool:
        first = S.shift_study(material, hold, motion, fill=0.02, fidelity="quick", fillings=2,
                              executor=pool, checkpoints=Checkpoints(str(tmp_path), resume=False))
        again = S.shift_study(material, hold, motion, fill=0.02, fidelity="quick", fillings=2,
                              executor=pool, checkpoints=Checkpoints(str(tmp_path), resume=True))
    assert calls == [0, 1]                          # the second study ran nothing
    assert again[0]["shift"]["permanent_shift_d"] == first[0]["shift"]["permanent_shift_d"]


def test_coupled_needs_a_ship_and_the_waves(tmp_path, capsys):
    hold = str(ROOT / "holds" / "panamax.yaml")
    ship = str(ROOT / "ships" / "panamax.yaml")
    cases = [
        (["--coupled", "--wave-slope-deg", "3", "--wave-period-s", "14"], "--ship"),
        (["--coupled", "--ship", ship, "--wave-period-s", "14"], "--wave-slope-deg"),
        (["--coupled", "--ship", ship, "--wave-slope-deg", "3", "--wave-period-s", "14",
          "--roll-deg", "20"], "--roll-deg"),
        (["--roll-deg", "20", "--roll-period-s", "14", "--ship", str(tmp_path / "x.yaml")],
         "x.yaml"),
    ]
    for flags, needle in cases:
        assert main(["shift", str(GLASS), "--hold", hold, *flags,
                     "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err
        assert needle in err and "Traceback" not in err


def test_a_bad_motion_file_exits_2_naming_the_row_and_column(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("# roll_axis_height_m: 8.65; roll_positive: starboard_up\n"
                   "t_s,sway_m,heave_m,roll_deg\n"
                   + "".join(f"{k * 0.5},0,0,{k % 5}\n" for k in range(12))
                   + "6.0,0,0,abc\n")
    code = main(["shift", str(GLASS), "--hold", str(ROOT / "holds" / "panamax.yaml"),
                 "--motion", str(bad), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "bad.csv" in err and "row 15" in err and "roll_deg" in err


def test_every_committed_shift_report_renders_with_every_variable_present(tmp_path):
    """The committed example reports (reports/shift/*/results.json) render strictly: no
    variable the template reads is missing, and no NaN or inf is printed."""
    import re
    import shutil
    from imsbc_tool.report.shift import render_shift_report
    folders = sorted((ROOT / "reports" / "shift").glob("*/results.json"))
    assert folders, "no committed shift reports"
    for path in folders:
        out = tmp_path / path.parent.name
        shutil.copytree(path.parent, out)
        results = json.loads(path.read_text())
        html = render_shift_report(results, out, strict=True).read_text()
        assert not re.search(r"\bnan\b|\binf\b", html, re.IGNORECASE), path
