"""Stability at the extremes (issue 6): every case gives a sensible result or a clear error,
never a NaN or a silent wrong number. Tilts run in a small box (48 x 16 mm, about 80
glass beads) so the whole matrix stays cheap; the physics of the regulatory-size tests is
checked in test_tilting_box and test_shaking."""
import dataclasses
import math
import re

import numpy as np
import pytest

from imsbc_tool.engine import EngineError, Simulation
from imsbc_tool.experiments.collision import head_on_collision
from imsbc_tool.experiments.shaking import (SHAKE_OVERLAP_GUARD, fill_tank, shake,
                                            shake_stiffness_scale)
from imsbc_tool.experiments.tilting_box import MAX_ANGLE_DEG, run_filling
from imsbc_tool.fidelity import get_preset
from imsbc_tool.material import load_material
from imsbc_tool.scenes import contact_model
from imsbc_tool.scenes.box import Box
from imsbc_tool.scenes.packing import hex_lattice

GLASS = "materials/glass_beads.yaml"
SMALL = dataclasses.replace(get_preset("quick"), name="small", box_scale=0.08)
SLOW_APPROACH = dataclasses.replace(SMALL, box_scale=0.05, pretilt_rate_deg_per_s=5.0,
                                    pretilt_until_deg=25.0)     # 30 x 10 mm, about 36 beads


@pytest.fixture(scope="module")
def glass():
    return load_material(GLASS)


def _sensible(f):
    """A filling's result is a number in range or an explicit 'no onset', all finite."""
    if f.onset_angle_deg is None:
        assert f.message.startswith("no onset") and f"{MAX_ANGLE_DEG:g}" in f.message
    else:
        assert 0.0 < f.onset_angle_deg <= MAX_ANGLE_DEG
    if not f.confirmed:
        # no slide in bulk: the tilt went on to its end, and ended there (it once went
        # on for ever, its angle at the end being 60 deg only to rounding)
        angle, t = f.trace["angle_deg"], f.trace["time_s"]
        assert angle[-1] == pytest.approx(MAX_ANGLE_DEG, abs=1e-9)
        at_end = t[np.argmax(angle >= MAX_ANGLE_DEG - 1e-9)]
        assert t[-1] - at_end <= 0.1, f"the tilt went on {t[-1] - at_end:.3g} s at its end"
    for name, col in f.trace.items():
        assert np.all(np.isfinite(col)), name
    for name, arr in f.snapshots.items():
        assert np.all(np.isfinite(np.asarray(arr, float))), name
    return f.onset_angle_deg


TILT_CASES = [
    ("friction 0", dict(friction=0.0), 5.0),
    ("friction 1.5", dict(friction=1.5, rolling_friction=0.2), 5.0),
    ("restitution 0.99", dict(restitution=0.99), 5.0),
    ("diameter spread 0", dict(diameter_rel_std=0.0), 5.0),
    ("diameter spread 0.2", dict(diameter_rel_std=0.2), 5.0),
    ("tilt 30 deg/s", {}, 30.0),
    ("tilt 0.1 deg/s", {}, 0.1),
]


@pytest.mark.physics
@pytest.mark.parametrize("overrides, rate", [c[1:] for c in TILT_CASES],
                         ids=[c[0] for c in TILT_CASES])
def test_tilt_extremes_are_sensible(glass, overrides, rate):
    # the slowest rate runs in a smaller box (about 36 beads; seed 2 slid at 42 deg at
    # quick's previous step and at 49 deg at 0.3 t_R), approaches at 5 deg/s up to 25 deg
    # and tilts at the extreme rate from there: the detector still meets 0.1 deg/s (a
    # confirmed slide, or the tilt's end at 60 deg, which _sensible checks), at about half
    # the cost of the 80-bead box (whose seed 1 slid at 58 deg: 330 s of tilt at 0.1 deg/s)
    slow = rate < 0.3
    fid = SLOW_APPROACH if slow else SMALL
    f = run_filling(glass.with_overrides(**overrides), fid, rate, seed=2 if slow else 1)
    _sensible(f)
    assert not f.pretilt_repeated


@pytest.mark.physics
@pytest.mark.parametrize("seed", [0, 1])
def test_the_widest_size_spread_assesses(glass, seed):
    """The schema's widest size spread (0.3: grains from 0.25 d to 1.9 d) fills, tilts and
    slides in the quick box. Poured from a lattice at the largest grain's spacing, such a
    bed fell about 25 d and every filling failed in the pour (overlap past its guard);
    spread 0.2 failed one filling in two."""
    f = run_filling(glass.with_overrides(diameter_rel_std=0.3), get_preset("quick"), 5.0,
                    seed=seed)
    assert _sensible(f) is not None and f.confirmed


def test_deposit_lattice_places_every_grain_clear_and_low():
    """The pour's starting lattice: no two grains and no grain and wall within (1 + gap) of
    touching, every grain inside the box, and the lattice not much taller than the bed it
    settles into, whatever the spread: under 1.5 times the height of the same grains at
    the 2D random close packing (400 grains in a 32 d wide box; the lattice at the largest
    grain's spacing, hex_lattice, is 3.1 times as tall at spread 0.3)."""
    from imsbc_tool.scenes.packing import (PACKING_FRACTION_2D, deposit_lattice, draw_radii,
                                           hex_lattice)
    d, width = 3e-3, 0.096
    for spread in (0.0, 0.05, 0.3):
        rng = np.random.default_rng(4)
        r = draw_radii(rng, 400, d, spread)
        p = deposit_lattice(r, 0.0, width, 0.0, rng=rng, gap=0.02)
        sep = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1)) / (r[:, None] + r[None])
        np.fill_diagonal(sep, np.inf)
        assert sep.min() >= 1.02 * (1 - 1e-12)
        assert (p[:, 0] - r).min() > 0 and (p[:, 0] + r).max() < width and (p[:, 1] - r).min() > 0
        packed_height = np.pi * (r ** 2).sum() / PACKING_FRACTION_2D / width
        assert (p[:, 1] + r).max() < 1.5 * packed_height, spread
        if spread == 0.3:
            q = hex_lattice(r, 0.0, width, 0.0)
            assert (q[:, 1] + r).max() > 2.5 * packed_height


STANDARD_SMALL = dataclasses.replace(get_preset("standard"), name="small standard",
                                     box_scale=0.08)
DAMPED = [0.05, 0.2]               # strongly damped contacts (issue 18): the schema's lower
                                   # bound and a value four times it (0.1 between them ran
                                   # too until the suite outgrew its 15 minutes; it passed
                                   # every case whenever run)


@pytest.mark.physics
@pytest.mark.parametrize("fidelity", [SMALL, STANDARD_SMALL], ids=["quick", "standard"])
@pytest.mark.parametrize("e", DAMPED)
def test_damped_tilt_settles_and_slides(glass, e, fidelity):
    """Strongly damped beads fill (the bed settles), tilt and slide at quick and standard
    settings: a result in range, every value finite."""
    assert _sensible(run_filling(glass.with_overrides(restitution=e), fidelity, 5.0,
                                 seed=1)) is not None


@pytest.mark.physics
@pytest.mark.parametrize("axis, frequency_hz", [("heave", 2.0), ("sway", 1.5)])
@pytest.mark.parametrize("e", DAMPED[:1])       # the schema's lowest, the hardest case
def test_damped_shaking_gives_a_result(glass, e, axis, frequency_hz):
    """Strongly damped beads in the shaken tank (a shallow bed, one measured cycle) above
    the critical frequency: a finite response that shows the bed taking off (heave:
    Gamma = 1.6) or sliding (sway: Gamma = 0.9, above tan of the beads' angle), or a clear
    error naming the step or the overlap. Quick and standard shake the same tank with the
    same contacts here (the landing bound sets the stiffness, the shaking guard the
    overlap limit) and differ at most in the Rayleigh bound on the step, quick's at least
    standard's (both 0.3 t_R today), which the test checks: quick's run, the coarser
    step, stands for both."""
    m = glass.with_overrides(restitution=e)
    quick, standard = (dataclasses.replace(get_preset(p), box_scale=0.08, tank_length_d=None)
                       for p in ("quick", "standard"))      # both in the seed's tank
    scales = [shake_stiffness_scale(m, f, 0.1, frequency_hz, 0.1) for f in (quick, standard)]
    assert scales[0] == scales[1]
    assert quick.rayleigh_fraction >= standard.rayleigh_fraction
    for f in (quick, standard):
        opts = f.engine_options()
        opts["overlap_max"] = max(opts["overlap_max"], SHAKE_OVERLAP_GUARD)
        assert opts == {**quick.engine_options(), "overlap_max": SHAKE_OVERLAP_GUARD,
                        "rayleigh_fraction": f.rayleigh_fraction}
    try:
        run = shake(m, quick, axis, frequency_hz, amplitude_m=0.1, fill_fraction=0.1,
                    measure_cycles=1)
    except EngineError as exc:
        assert exc.kind in ("dt", "overlap") and re.search(r"\d", str(exc))
        return
    assert all(np.all(np.isfinite(c)) for c in run.trace.values())
    moved = run.response_vertical_d if axis == "heave" else run.response_d
    assert moved > 0.1


@pytest.mark.physics
def test_friction_extremes_order(glass):
    """The onset rises from friction 0 to 1.5 with rolling resistance (frictionless beads
    still interlock with the rough floor, so theirs is not zero). Means of three fillings
    in the quick box (about 370 beads): the bulk-slide onset of one filling of the 48 x 16
    mm box scatters by +-8 deg (seen: 26 to 43 deg at mu = 0.11), which hides the trend; a
    filling whose bed never slid in bulk counts as 60 deg. The file's 0.11 between them
    (measured 17.7, 25.0 and 38.0 deg) ran too until the suite outgrew its 15 minutes; the
    order at moderate friction is test_tilting_box's (0.1 against 0.6)."""
    quick = get_preset("quick")

    def mean_onset(**ov):
        angles = []
        for seed in (1, 2, 3):
            f = run_filling(glass.with_overrides(**ov), quick, 5.0, seed=seed)
            _sensible(f)
            angles.append(f.onset_angle_deg if f.confirmed else MAX_ANGLE_DEG)
        return float(np.mean(angles))

    low = mean_onset(friction=0.0)
    high = mean_onset(friction=1.5, rolling_friction=0.2)
    assert 0.0 < low and high > low + 13.0, (low, high)


@pytest.mark.parametrize("e", [0.05, 0.99])
def test_restitution_extremes_match_the_ode(glass, e):
    """The damping constant is solved for e = 0.05 and 0.99 (the ODE gives them back) and
    the engine reproduces both within 1 % at its automatic step (the viscous resolution
    bound; before it, e = 0.05 came out 0.0481, 4 % low)."""
    m = glass.with_overrides(restitution=e)
    r = head_on_collision(m, m.restitution_speed_m_per_s, stiffness_scale=1e-3)
    assert r.restitution_reference == pytest.approx(e, rel=1e-6)
    assert r.restitution == pytest.approx(r.restitution_reference, rel=1e-2)


@pytest.mark.physics
def test_ten_particles(glass):
    """A box that holds about ten beads: a result (slide or 'no onset'), not an error."""
    tiny = dataclasses.replace(SMALL, box_scale=0.035)
    f = run_filling(glass, tiny, 5.0, seed=2)
    assert 5 <= f.particles <= 20
    _sensible(f)


def test_box_too_small_is_a_clear_error(glass):
    with pytest.raises(ValueError, match="too small for its wall particles"):
        run_filling(glass, dataclasses.replace(SMALL, box_scale=0.01), 5.0, seed=0)


def test_empty_box_is_a_clear_error(glass):
    cm = contact_model(glass.contact_constants(1e-3))
    with pytest.raises(ValueError, match="radii_m must be 0 positive numbers"):
        Simulation(np.zeros((0, 2)), [], 2500.0, cm)


@pytest.mark.parametrize("fraction", [0.0, 1.2, 1.5])
def test_empty_or_overfilled_tank_is_a_clear_error(glass, fraction):
    with pytest.raises(ValueError, match="must be within 0.05..0.95"):
        fill_tank(glass, SMALL, fraction, 0, 1e-3)


def test_full_modulus_in_the_regulatory_box_is_stable(glass):
    """The real modulus (no softening) in the full 600 x 200 mm box: about 12,000 beads on
    a lattice, a few hundred steps at the automatic dt; every value stays finite and the
    step is the stated fraction of the real contact time."""
    box = Box.regulatory(1.0, glass.diameter_m)
    cc = glass.contact_constants(1.0)
    rng = np.random.default_rng(0)
    radii = np.full(int(box.length_m / glass.diameter_m) * 40, 0.5 * glass.diameter_m)
    pos = hex_lattice(radii, 0.0, box.length_m, 0.0, rng=rng, jitter=0.1)
    sim = Simulation(pos, radii, cc.density_kg_per_m3, contact_model(cc), box.walls(),
                     domain_m=box.domain(0.05))
    assert sim.n > 7000
    ts = sim.timestep
    assert sim.dt == pytest.approx(min(ts.bounds_s.values()))
    assert sim.dt < 1e-6                        # the real glass modulus: a sub-microsecond step
    obs = sim.advance(300)
    assert np.all(np.isfinite(obs)) and np.all(np.isfinite(sim.pos))


@pytest.mark.parametrize("factor", [1.0, 30.0])
def test_dt_at_and_beyond_the_limit(glass, factor):
    """A settling bed at the automatic dt runs; at 30x that dt the engine stops with an
    error that names a safe step."""
    cc = glass.contact_constants(1e-3)
    box = Box.regulatory(0.08, glass.diameter_m)
    radii = np.full(40, 0.5 * glass.diameter_m)
    pos = hex_lattice(radii, 0.0, box.length_m, 0.0, rng=np.random.default_rng(1), jitter=0.3)
    probe = Simulation(pos, radii, cc.density_kg_per_m3, contact_model(cc), box.walls(),
                       domain_m=box.domain(0.02))
    sim = Simulation(pos, radii, cc.density_kg_per_m3, contact_model(cc), box.walls(),
                     domain_m=box.domain(0.02), dt_s=factor * probe.dt)
    if factor == 1.0:
        for _ in range(20):
            assert np.all(np.isfinite(sim.advance(200)))
    else:
        with pytest.raises(EngineError, match=r"dt|step") as info:
            for _ in range(200):
                sim.advance(50)
        assert re.search(r"\d\.\d+e-0\d s", str(info.value)), str(info.value)


@pytest.mark.physics
@pytest.mark.parametrize("frequency_hz", [10.0, 0.05])
def test_shaking_extremes(glass, frequency_hz):
    """10 Hz at 0.1 m (Gamma = 40): the contacts are stiffened for the landing speed and
    the run gives a finite, large response, or a clear EngineError; 0.05 Hz (Gamma =
    0.001): the bed moves with the tank (response far below the thresholds)."""
    try:
        run = shake(glass, SMALL, "heave", frequency_hz, amplitude_m=0.1, fill_fraction=0.2,
                    measure_cycles=1)
    except EngineError as exc:
        assert "dt" in str(exc) or "overlap" in str(exc)
        return
    assert math.isfinite(run.response_d) and math.isfinite(run.response_vertical_d)
    assert all(np.all(np.isfinite(c)) for c in run.trace.values())
    if frequency_hz < 1:
        assert run.response_vertical_d < 0.02 and run.response_d < 0.05
    else:
        assert run.response_vertical_d > 0.1
