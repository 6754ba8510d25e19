"""Shaken tank (VALIDATION.md 7): a bed on a vertically oscillating floor stays on it below
Gamma = A (2 pi f)^2 / g = 1 and takes off above. Independent reference: a completely
inelastic single mass on the floor leaves it when the floor's downward acceleration
exceeds g; its flight height relative to the floor is 0 for Gamma <= 1 and, at Gamma =
1.5, about 9 d at A = 0.1 m and 1.8 d at A = 0.02 m (half peak-to-peak, d = 3 mm; computed
in the test). The test shakes at A = 0.02 m: the same Gamma at a higher frequency, with
slower landings, so it runs in seconds."""
import math

import numpy as np
import pytest

from imsbc_tool.experiments.shaking import gamma, shake
from imsbc_tool.fidelity import get_preset
from imsbc_tool.material import load_material

G = 9.80665
A = 0.10


def inelastic_flight_half_p2p_d(gamma_value, d=3e-3, cycles=12, steps_per_cycle=20000, A=A):
    """Half peak-to-peak height of a perfectly inelastic ball above a plate z = A sin(wt)."""
    w = math.sqrt(gamma_value * G / A)
    dt = 2 * math.pi / w / steps_per_cycle
    t = np.arange(cycles * steps_per_cycle) * dt
    zp, vp, ap = A * np.sin(w * t), A * w * np.cos(w * t), -A * w * w * np.sin(w * t)
    z, v, on, rel = zp[0], vp[0], True, np.empty_like(t)
    for k in range(t.size):
        if on:
            z, v = zp[k], vp[k]
            on = not ap[k] < -G
        else:
            z += v * dt - 0.5 * G * dt * dt
            v -= G * dt
            if z <= zp[k]:
                z, v, on = zp[k], vp[k], True
        rel[k] = z - zp[k]
    rel = rel[t.size // 2:]
    return 0.5 * (rel.max() - rel.min()) / d


def f_for_gamma(g_value, A=A):
    return math.sqrt(g_value * G / A) / (2 * math.pi)


def test_reference_model():
    assert inelastic_flight_half_p2p_d(0.9) == 0.0
    assert inelastic_flight_half_p2p_d(1.5) > 5.0
    assert gamma(A, f_for_gamma(1.3)) == pytest.approx(1.3)


@pytest.mark.physics
def test_heave_below_and_above_gamma_one():
    glass = load_material("materials/glass_beads.yaml")
    quick = get_preset("quick")
    a = 0.02
    below = shake(glass, quick, "heave", f_for_gamma(0.8, a), amplitude_m=a, seed=1)
    above = shake(glass, quick, "heave", f_for_gamma(1.5, a), amplitude_m=a, seed=1)
    assert inelastic_flight_half_p2p_d(0.8, A=a) == 0.0
    single_mass = inelastic_flight_half_p2p_d(1.5, A=a)
    assert single_mass > 1.0 and single_mass < 3.0
    # below Gamma = 1 the bed rides on the floor: only elastic motion, well under 0.1 d
    assert below.response_vertical_d < 0.05
    # above, it takes off every cycle, by a good part of the single mass's flight
    assert above.response_vertical_d > 0.3 * single_mass
    assert above.particles > 300 and below.particles > 300


def test_staircase_below_gamma_one_stays_on_the_floor():
    """The hysteresis staircase on one bed: both steps below Gamma = 1 (0.72, 0.99 at
    A = 0.02 m) leave the bed riding on the floor."""
    from imsbc_tool.experiments.shaking import staircase_response
    glass = load_material("materials/glass_beads.yaml")
    steps = staircase_response(glass, get_preset("quick"), "heave", (3.0, 3.5), amplitude_m=0.02)
    assert [f for f, _, _ in steps] == [3.0, 3.5]
    assert gamma(0.02, 3.5) < 1.0
    assert all(v < 0.05 for _, _, v in steps)


@pytest.mark.physics
def test_heave_in_a_3d_slab_rides_below_gamma_one_and_takes_off_above(tmp_path, monkeypatch):
    """The shaking tank in 3D (a periodic slab 3 mean diameters deep) through the whole
    assessment, on a coarse cargo (6 mm beads, 730 spheres, so that it runs in seconds):
    the search's two runs at Gamma = 0.8 and 1.5 (A = 0.02 m) bracket the take-off the
    single inelastic mass has at Gamma = 1, the bed riding on the floor below it and
    flying by a good part of the single mass's height above; the section states the 3D
    tank, and the report renders every variable it reads."""
    import json
    from imsbc_tool import api
    from imsbc_tool.experiments import assessment
    from imsbc_tool.report.html import render_report
    a, d = 0.02, 6e-3
    low, high = f_for_gamma(0.8, a), f_for_gamma(1.5, a)
    orig = assessment.critical_frequency_search
    monkeypatch.setattr(assessment, "critical_frequency_search", lambda *args, **kw: orig(
        *args, **kw, f_min_hz=low, f_max_hz=high, coarse_hz=(low, high), tolerance_hz=5.0))
    coarse = load_material("materials/glass_beads.yaml").with_overrides(diameter_m=d)
    import dataclasses
    slab = dataclasses.replace(get_preset("quick"), tank_length_d=None).in_3d(3.0)
    done = api.assess(coarse, tests=["heave"], fidelity=slab, jobs=2, amplitude_m=a,
                      fill_fraction=0.6)
    heave = done.results["heave"]
    assert heave["dimension"] == 3 and heave["side_walls"] is False
    assert heave["tank_depth_m"] == pytest.approx(3 * d)
    assert heave["particles"] > 600        # a 2D bed of this tank holds about 225
    below, above = heave["sweep"]
    single_mass = inelastic_flight_half_p2p_d(1.5, d=d, A=a)
    assert below["response_vertical_d"] < 0.05
    assert above["response_vertical_d"] > 0.3 * single_mass
    assert heave["bracket_hz"] == pytest.approx([low, high])
    out = tmp_path / "slab"
    done.save(out)
    html = (out / "index.html").read_text()
    assert ("a 192 x 64 mm tank (32 mean grain diameters long, the seed's) with a lid, in 3D as a "
            "slab periodic over 18 mm (3 mean diameters) of depth") in html
    render_report(json.loads((out / "results.json").read_text()), out, strict=True)


def test_tank_in_grain_diameters():
    """``tank_length_d``: None keeps the seed's 192 x 64 mm tank for every cargo; a length
    in diameters scales the tank with the grain (a third as high), never beyond the Code's
    600 mm; a bad length is refused with the field and the value. The presets' tanks are
    48 d (quick) and 64 d long: for 3 mm grains 64 d is the seed's tank to the last bit."""
    import dataclasses
    from imsbc_tool.experiments.shaking import tank, tank_for
    glass = load_material("materials/glass_beads.yaml")
    urea = load_material("materials/urea_prills.yaml")
    quick = dataclasses.replace(get_preset("quick"), tank_length_d=None)
    assert get_preset("quick").tank_length_d == 48.0
    for preset in ("standard", "reference"):
        t, seed = tank_for(glass, get_preset(preset)), tank(wall_diameter_m=glass.diameter_m)
        assert (t.length_m, t.height_m) == (seed.length_m, seed.height_m)
    assert tank_for(urea, get_preset("standard")).length_m == pytest.approx(64 * 1.8e-3)
    for m in (glass, urea):
        seed = tank_for(m, quick)
        assert (seed.length_m, seed.height_m) == pytest.approx((0.192, 0.064), rel=1e-12)
    in_d = dataclasses.replace(quick, tank_length_d=48.0)
    for m in (glass, urea):
        t = tank_for(m, in_d)
        assert t.length_m == pytest.approx(48 * m.diameter_m, rel=1e-12)
        assert t.height_m == pytest.approx(16 * m.diameter_m, rel=1e-12)
        assert t.lid and t.wall_diameter_m == m.diameter_m
    coarse = glass.with_overrides(diameter_m=20e-3)
    assert tank_for(coarse, in_d).length_m == pytest.approx(0.6, rel=1e-12)   # the Code's
    slab = tank_for(glass, dataclasses.replace(in_d.in_3d(4.0)))
    assert slab.length_m == pytest.approx(48 * glass.diameter_m) and slab.period_z_m > 0
    for bad in (0.0, -5.0, float("nan"), True, "64"):
        with pytest.raises(ValueError, match=f"Fidelity.tank_length_d = {bad!r}: must be a "
                                             "positive number"):
            dataclasses.replace(quick, tank_length_d=bad)


def test_fidelity_refuses_bad_search_settings():
    """search_tolerance_hz must be a positive number, sway_pair_rel a number in (0, 1),
    heave_pair_rel None or a number in (0, 1)."""
    import dataclasses
    import re
    quick = get_preset("quick")
    for bad in (0.0, -0.02, float("nan"), True, "0.02"):
        with pytest.raises(ValueError, match=re.escape(
                f"Fidelity.search_tolerance_hz = {bad!r}: must be a number above 0")):
            dataclasses.replace(quick, search_tolerance_hz=bad)
    for bad in (0.0, 1.0, 1.5, float("inf")):
        with pytest.raises(ValueError, match=re.escape(
                f"Fidelity.sway_pair_rel = {bad!r}: must be a number above 0 and below 1")):
            dataclasses.replace(quick, sway_pair_rel=bad)
    for bad in (0.0, 1.0, float("nan"), True, "0.05"):
        with pytest.raises(ValueError, match=re.escape(
                f"Fidelity.heave_pair_rel = {bad!r}: must be None or a number above 0 and "
                "below 1")):
            dataclasses.replace(quick, heave_pair_rel=bad)


def test_assess_tank_length_flag_and_bed_too_shallow(tmp_path, capsys):
    """``assess --tank-length-d``: a zero length is refused (exit 2); a 24 d tank half
    filled holds a bed of 4 layers, below the 6 a bulk response needs: the search is not
    run, and the section says which tank, with no run (and in seconds)."""
    import json
    from imsbc_tool import cli
    glass = "materials/glass_beads.yaml"
    with pytest.raises(SystemExit) as stop:
        cli.assess_main([glass, "--tests", "heave", "--tank-length-d", "0"])
    assert stop.value.code == 2
    assert "--tank-length-d" in capsys.readouterr().err
    out = tmp_path / "o"
    assert cli.assess_main([glass, "--tests", "heave", "--fidelity", "quick",
                            "--tank-length-d", "24", "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    assert res["fidelity"]["tank_length_d"] == 24.0
    heave = res["heave"]
    assert heave["in_scope"] is False and heave["sweep"] == []
    assert heave["tank_length_m"] == pytest.approx(0.072)
    assert heave["reason"].startswith("not run: the 72 x 24 mm tank filled to 0.5 holds a "
                                      "bed of 12 mm, 4.0 layers of 3 mm grains")


@pytest.mark.parametrize("argv, said", [
    (["--tank-length-d", "10"], "Fidelity.tank_length_d = 10.0: must be at least 19 mean "
                                "diameters"),
    (["--dimension", "3", "--side-walls"], "depth_d = 0 (the Code's 400/600 of the tank's "
                                           "length) (--depth-d) with side walls for the "
                                           "heave test"),
    (["--dimension", "3", "--side-walls", "--depth-d", "30"], "give --depth-d D with 3 <= D "
                                                              "<= 24 mean diameters"),
])
def test_a_tank_that_cannot_be_shaken_is_refused_before_any_run(argv, said, tmp_path, capsys):
    from imsbc_tool import cli
    out = tmp_path / "o"
    assert cli.assess_main(["materials/glass_beads.yaml", "--tests", "tilt,heave",
                            "--fidelity", "quick", "--out", str(out)] + argv) == 2
    assert said in capsys.readouterr().err
    assert not (out / "results.json").exists()


def test_an_assessments_two_searches_fill_their_bed_once(monkeypatch):
    """SharedFills: two threads asking for the same bed at once get the one packing
    filled once; other arguments fill another bed; a fill that fails gives every waiting
    caller its error and is not kept (the next call fills again)."""
    import threading
    import time
    from imsbc_tool.engine import EngineError
    from imsbc_tool.experiments import shaking
    calls, fail = [], []

    def slow_fill(material, fidelity, fill_fraction, seed, scale):
        calls.append(seed)
        time.sleep(0.3)
        if fail:
            raise EngineError("stand-in failure", kind="overlap")
        return object()

    monkeypatch.setattr(shaking, "fill_tank", slow_fill)
    material, quick = load_material("materials/glass_beads.yaml"), get_preset("quick")
    fills = shaking.SharedFills()

    def both(seed):
        got = []

        def ask():
            try:
                got.append(fills.fill(material, quick, 0.5, seed, 1e-3))
            except EngineError as exc:
                got.append(exc)
        threads = [threading.Thread(target=ask) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return got

    first = both(0)
    assert calls == [0] and first[0] is first[1]
    assert fills.fill(material, quick, 0.5, 0, 1e-3) is first[0] and calls == [0]
    assert both(1)[0] is not first[0] and calls == [0, 1]
    fail.append(True)
    failed = both(2)
    assert calls == [0, 1, 2] and all(isinstance(x, EngineError) for x in failed)
    assert isinstance(both(2)[0], EngineError) and calls == [0, 1, 2, 2]


def test_the_heave_pair_setting_is_in_the_keys_only_where_it_acts():
    """Fidelity.todict() (results.json, checkpoint and trade-row keys) has heave_pair_rel
    where an anchored search uses it or it is set, and not for a sweep at its default, so
    a sweep's stored rows and checkpoints keep the keys they had before it existed."""
    import dataclasses
    standard, quick = get_preset("standard"), get_preset("quick")
    assert standard.search == "sweep" and "heave_pair_rel" not in standard.todict()
    assert quick.todict()["heave_pair_rel"] is None
    assert "heave_pair_rel" in dataclasses.replace(standard, search="anchored").todict()
    assert dataclasses.replace(standard, heave_pair_rel=0.05).todict()["heave_pair_rel"] == 0.05
