"""Onset detector and free-surface angle on synthetic inputs with known answers."""
import numpy as np
import pytest

from imsbc_tool.analysis import (OnsetCriteria, detect_slide_onset, downslope_motion,
                                 free_surface_angle, surface_profile)

D = 3e-3                  # particle diameter [m]
RATE_DEG_PER_S = 0.3      # tilt rate [deg/s]
X0 = 0.09                 # mass centre at rest, box frame [m]


def _trace(dt_s=0.1, max_deg=40.0):
    """Time [s] and tilt [rad] of a constant-rate tilt from 0 to max_deg."""
    t = np.arange(0.0, max_deg / RATE_DEG_PER_S + 1e-9, dt_s)
    return t, np.radians(RATE_DEG_PER_S * t)


def _step(angle_rad, at_deg, size_d, duration_s=0.0):
    """Downslope displacement [d] of a slip of size_d starting at at_deg, linear over
    duration_s (0 = a step between samples)."""
    t_rel = (np.degrees(angle_rad) - at_deg) / RATE_DEG_PER_S
    if duration_s == 0.0:
        return size_d * (t_rel >= 0)
    return size_d * np.clip(t_rel / duration_s, 0.0, 1.0)


def _detect(t, a, s_d, downslope=+1, **kw):
    x = X0 + downslope * s_d * D
    y = np.full_like(t, 0.03)
    return detect_slide_onset(t, a, x, y, D, downslope=downslope, **kw)


def _sens(onset):
    return dict(onset.sensitivity)


def test_clean_step_detected_within_sample_spacing():
    t, a = _trace(dt_s=0.1)                         # 0.03 deg per sample
    spacing = RATE_DEG_PER_S * 0.1
    res = _detect(t, a, _step(a, 22.0, 3.0))
    assert res.found
    assert abs(res.onset_angle_deg - 22.0) <= spacing
    assert res.refinement == "displacement_crossing"
    assert res.onset_time_s == pytest.approx(22.0 / RATE_DEG_PER_S, abs=0.1)
    assert "22.0 deg" in res.message


@pytest.mark.parametrize("dt_s", [0.01, 0.05, 1.0, 3.0])
def test_clean_step_any_sampling(dt_s):
    t, a = _trace(dt_s=dt_s)
    res = _detect(t, a, _step(a, 22.0, 3.0))
    assert abs(res.onset_angle_deg - 22.0) <= RATE_DEG_PER_S * dt_s + 1e-9


def test_creep_does_not_trigger_step_does():
    t, a = _trace()
    deg = np.degrees(a)
    creep = 0.004 * deg                 # 0.004 d/deg = 0.0012 d/s; 0.08 d by 20 deg
    s = creep + _step(a, 27.0, 2.0, duration_s=1.0)
    res = _detect(t, a, s)
    # creep alone passed the displacement threshold long before, at ~12.5 deg
    assert np.interp(0.05, creep, deg) < 13.0
    assert res.found
    assert res.refinement == "velocity_rise"
    # the velocity rise can lead the true start by up to half the smoothing window
    lead = RATE_DEG_PER_S * 0.5 * res.criteria.smoothing_window_s
    assert 27.0 - lead - 0.03 <= res.onset_angle_deg <= 27.0 + 0.03
    # creep alone: no onset
    assert not _detect(t, a, creep).found


def test_creep_below_threshold_then_step_uses_crossing():
    t, a = _trace()
    s = 0.001 * np.degrees(a) + _step(a, 27.0, 2.0)   # creep reaches only 0.027 d
    res = _detect(t, a, s)
    assert res.refinement == "displacement_crossing"
    assert abs(res.onset_angle_deg - 27.0) <= 0.03


def test_noise_on_flat_trace_gives_no_onset():
    rng = np.random.default_rng(20240501)
    t, a = _trace()
    s = rng.normal(0.0, 0.01, t.size)               # 0.01 d rms, well below 0.05 d
    res = _detect(t, a, s)
    assert not res.found
    assert res.onset_angle_deg is None and res.onset_time_s is None
    assert all(ang is None for thr, ang in res.sensitivity if thr >= 0.05)


def test_noise_plus_step():
    rng = np.random.default_rng(7)
    t, a = _trace()
    s = rng.normal(0.0, 0.005, t.size) + _step(a, 31.0, 2.0)
    res = _detect(t, a, s)
    assert res.found
    assert abs(res.onset_angle_deg - 31.0) <= 0.06


def test_no_slide_reports_max_angle_and_no_angle():
    t, a = _trace(max_deg=37.5)
    res = _detect(t, a, np.zeros_like(t))
    assert not res.found
    assert res.onset_angle_deg is None and res.detected_angle_deg is None
    assert res.max_angle_deg == pytest.approx(37.5)
    assert res.message == "no onset up to 37.5 deg"
    assert all(ang is None for _, ang in res.sensitivity)
    d = res.todict()
    assert d["found"] is False and d["onset_angle_deg"] is None


def test_stick_slip_criterion_moves_the_answer():
    t, a = _trace()
    # first slip of 0.1 d at 20 deg (over 0.3 s), quiet, bulk slide of 5 d at 24 deg (2 s)
    s = _step(a, 20.0, 0.1, duration_s=0.3) + _step(a, 24.0, 5.0, duration_s=2.0)
    # the default criteria (0.1 d at 0.5 d/s) look for the bulk avalanche ...
    assert _detect(t, a, s).onset_angle_deg == pytest.approx(24.0, abs=0.1)
    # ... a small, slow criterion picks the first slip, which the bulk rule reports as a
    # precursor: the onset is still the start of the slide that reaches 1 d
    res = _detect(t, a, s, criteria=OnsetCriteria(displacement_d=0.05, velocity_d_per_s=0.05))
    sens = _sens(res)
    assert res.first_slip_angle_deg == pytest.approx(20.0, abs=0.1)
    assert res.confirmed and res.onset_angle_deg == pytest.approx(24.0, abs=0.1)
    assert [round(ang) for ang, _ in res.precursors] == [20]
    assert res.precursors[0][1] == pytest.approx(0.1, abs=0.01)
    assert sens[0.02] == pytest.approx(20.0, abs=0.1)
    assert sens[0.05] == pytest.approx(res.first_slip_angle_deg)
    assert sens[0.25] == pytest.approx(24.0, abs=0.1)    # only reached in the slide
    assert sens[1.0] == pytest.approx(24.0, abs=0.2)
    assert sens[1.0] > sens[0.5] > sens[0.25]           # crossings within one slide
    assert sens[1.0] - sens[0.05] > 3.5                  # the criterion is part of the answer
    big = _detect(t, a, s, criteria=OnsetCriteria(displacement_d=1.0, velocity_d_per_s=0.05))
    assert big.onset_angle_deg == pytest.approx(sens[1.0])
    assert big.criteria.displacement_d == 1.0


def test_a_first_slip_past_the_criterion_is_a_precursor_of_the_bulk_slide():
    """Stick-slip as a frictional bed shows it (VALIDATION.md case 9): a first slip of
    0.15 d at 28 deg passes the 0.1 d criterion, a quiet stretch, then the slide of 2 d at
    33 deg. The onset is the start of the slide that reaches 1 d (33 deg); the first slip
    is kept as a precursor with its angle and size."""
    t, a = _trace()
    s = _step(a, 28.0, 0.15, duration_s=0.2) + _step(a, 33.0, 2.0, duration_s=1.5)
    res = _detect(t, a, s)
    assert res.confirmed and res.onset_angle_deg == pytest.approx(33.0, abs=0.1)
    assert res.refinement == "velocity_rise"        # the displacement was above 0.1 d already
    assert res.first_slip_angle_deg == pytest.approx(28.0, abs=0.1)
    assert len(res.precursors) == 1
    assert res.precursors[0][0] == pytest.approx(28.0, abs=0.2)
    assert res.precursors[0][1] == pytest.approx(0.15, abs=0.02)
    assert "reached 1 d" in res.message and "1 earlier slip from 28" in res.message
    d = res.todict()
    assert d["confirmed"] is True and len(d["precursors"]) == 1


def test_two_precursors_then_the_slide():
    t, a = _trace()
    s = (_step(a, 21.0, 0.12, duration_s=0.2) + _step(a, 26.0, 0.3, duration_s=0.3)
         + _step(a, 30.0, 3.0, duration_s=1.0))
    res = _detect(t, a, s)
    assert res.onset_angle_deg == pytest.approx(30.0, abs=0.1)
    assert [round(ang) for ang, _ in res.precursors] == [21, 26]


def test_a_single_slide_is_its_own_bulk_onset():
    """One clean slide: the onset is the first slip's, confirmed, with no precursors (the
    bulk rule changes nothing where nothing slipped before)."""
    t, a = _trace()
    res = _detect(t, a, _step(a, 22.0, 3.0, duration_s=1.0))
    assert res.confirmed and res.precursors == ()
    assert res.onset_angle_deg == res.first_slip_angle_deg
    assert res.onset_angle_deg == pytest.approx(22.0, abs=0.1)


def test_a_slip_that_never_reaches_bulk_is_reported_unconfirmed():
    """A slip of 0.3 d at 25 deg and nothing more up to 40 deg: the onset is that slip's,
    not confirmed, and the message says why."""
    t, a = _trace()
    res = _detect(t, a, _step(a, 25.0, 0.3, duration_s=0.5))
    assert res.found and not res.confirmed
    assert res.onset_angle_deg == pytest.approx(25.0, abs=0.1)
    assert "not confirmed" in res.message and "0.30 d" in res.message
    assert "40.0 deg" in res.message


def test_upslope_motion_never_counts():
    t, a = _trace()
    s_down = _step(a, 22.0, 2.0)
    # the same motion, upslope: x decreases while downslope is +1
    x_up = X0 - s_down * D
    y = np.zeros_like(t)
    res = detect_slide_onset(t, a, x_up, y, D, downslope=+1)
    assert not res.found
    res = detect_slide_onset(t, a, x_up, y, D, downslope=-1)
    assert res.found and abs(res.onset_angle_deg - 22.0) <= 0.03


def test_spill_after_onset_does_not_move_it():
    t, a = _trace()
    # slide at 25 deg, then grains leave over the lower wall: the centre jumps back upslope
    s = _step(a, 25.0, 2.0, duration_s=1.0) - _step(a, 30.0, 4.0)
    res = _detect(t, a, s)
    assert res.onset_angle_deg == pytest.approx(25.0, abs=0.05)


def test_negative_tilt_reports_magnitude():
    t, a = _trace()
    res = _detect(t, -a, _step(a, 22.0, 2.0), downslope=-1)
    assert abs(res.onset_angle_deg - 22.0) <= 0.03
    assert res.max_angle_deg == pytest.approx(40.0, abs=0.05)


def test_reference_averages_initial_window():
    t, a = _trace()
    # a constant offset from an arbitrary starting position does not matter
    res = _detect(t, a, 0.3 + _step(a, 22.0, 2.0))
    assert abs(res.onset_angle_deg - 22.0) <= 0.03


def test_downslope_motion_units():
    t, a = _trace()
    raw, smooth, vel = downslope_motion(t, a, X0 + 0.01 * D * t, D)   # 0.01 d/s drift
    assert np.allclose(vel, 0.01)
    assert np.allclose(smooth, raw)
    assert raw.shape == smooth.shape == vel.shape == t.shape


def test_todict_is_plain():
    t, a = _trace()
    d = _detect(t, a, _step(a, 22.0, 2.0)).todict()
    assert d["criteria"]["displacement_d"] == OnsetCriteria().displacement_d
    assert isinstance(d["sensitivity"], list) and len(d["sensitivity"][0]) == 2


@pytest.mark.parametrize("kw, name", [
    (dict(com_x_m=np.zeros(4)), "com_x_m"),
    (dict(angle_rad=[0.0, np.nan, 0.2, 0.3, 0.4]), "angle_rad"),
    (dict(time_s=[0.0, 1.0, 1.0, 2.0, 3.0]), "time_s"),
    (dict(time_s=[0.0, 2.0, 1.0, 3.0, 4.0]), "time_s"),
    (dict(com_y_m=[0.0, np.inf, 0.0, 0.0, 0.0]), "com_y_m"),
    (dict(diameter_m=0.0), "diameter_m"),
    (dict(diameter_m=-1e-3), "diameter_m"),
    (dict(diameter_m=float("nan")), "diameter_m"),
    (dict(downslope=0), "downslope"),
    (dict(com_x_m=np.zeros((5, 1))), "com_x_m"),
])
def test_bad_inputs_name_the_argument(kw, name):
    args = dict(time_s=np.arange(5.0), angle_rad=np.linspace(0, 0.4, 5),
                com_x_m=np.zeros(5), com_y_m=np.zeros(5), diameter_m=D, downslope=1)
    args.update(kw)
    with pytest.raises(ValueError, match=name):
        detect_slide_onset(**args)


def test_too_few_samples():
    with pytest.raises(ValueError, match="time_s"):
        detect_slide_onset([0.0, 1.0], [0.0, 0.1], [0.0, 0.0], [0.0, 0.0], D)


@pytest.mark.parametrize("kw", [dict(displacement_d=0.0), dict(velocity_d_per_s=-1.0),
                                dict(smoothing_window_s=float("nan")),
                                dict(reference_window_deg=-1.0), dict(sensitivity_d=(0.1, 0))])
def test_bad_criteria(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        OnsetCriteria(**kw)


# --- free-surface angle -----------------------------------------------------------------
BOX_L = 0.192             # scaled box length [m]


def _inclined_lattice(angle_deg, r=D / 2, depth_rows=8):
    """Hexagonal lattice of disks whose rows are parallel to a surface through
    (BOX_L/2, 0.03) at angle_deg in the box frame; centres inside the box only."""
    a = np.radians(angle_deg)
    d = 2 * r
    u = np.arange(-200, 201) * d                       # along the surface
    pts = []
    for row in range(depth_rows):
        v = -r - row * d * np.sqrt(3) / 2              # below the surface line
        uu = u + (row % 2) * r
        pts.append(np.column_stack((uu, np.full_like(uu, v))))
    p = np.vstack(pts)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    p = p @ rot.T + np.array([BOX_L / 2, 0.03])
    p = p[(p[:, 0] > r) & (p[:, 0] < BOX_L - r) & (p[:, 1] > r)]
    return p, np.full(len(p), r)


@pytest.mark.parametrize("angle_deg", [0.0, 10.0, 25.0, -25.0])
def test_free_surface_angle_of_inclined_lattice(angle_deg):
    p, r = _inclined_lattice(angle_deg)
    assert free_surface_angle(p, r, BOX_L) == pytest.approx(angle_deg, abs=1e-6)


def test_free_surface_angle_with_jitter_and_empty_bins():
    rng = np.random.default_rng(3)
    p, r = _inclined_lattice(25.0)
    p = p + rng.normal(0.0, 0.05 * D, p.shape)
    keep = ~((p[:, 0] > 0.12) & (p[:, 0] < 0.14))        # a gap: empty bins
    ang = free_surface_angle(p[keep], r[keep], BOX_L)
    assert ang == pytest.approx(25.0, abs=1.0)
    x, top = surface_profile(p[keep], r[keep], BOX_L)
    assert not np.any((x > 0.12) & (x < 0.14))
    assert np.all((x >= 0.1 * BOX_L) & (x < 0.9 * BOX_L))


def test_free_surface_angle_ignores_wall_bins():
    p, r = _inclined_lattice(10.0)
    # a tall column of grains against the right wall must not bias the fit
    wall = np.column_stack((np.full(10, BOX_L - D), 0.06 + D * np.arange(10)))
    p2 = np.vstack((p, wall))
    r2 = np.full(len(p2), D / 2)
    assert free_surface_angle(p2, r2, BOX_L) == pytest.approx(10.0, abs=1e-6)


def test_free_surface_bad_inputs():
    p, r = _inclined_lattice(10.0)
    with pytest.raises(ValueError, match="positions_m"):
        free_surface_angle(p[:, :1], r, BOX_L)
    with pytest.raises(ValueError, match="radii_m"):
        free_surface_angle(p, r[:-1], BOX_L)
    with pytest.raises(ValueError, match="box_length_m"):
        free_surface_angle(p, r, 0.0)
    with pytest.raises(ValueError, match="occupied"):
        free_surface_angle(p[:2], r[:2], BOX_L)


@pytest.mark.parametrize("at_deg, counted", [(0.0, False), (5.0, True)])
def test_settling_as_the_tilt_starts_is_no_precursor(at_deg, counted):
    """A quick 0.08 d shift of the mass centre as the tilt starts (the last of the bed's
    settling, seen at 0.0 deg in acetate fillings) lies in the reference window (the first
    1 deg, whose mean position is the reference): it is not a slip, so no precursor; the
    same motion at 5 deg is one. The onset is the slide's either way."""
    t, a = _trace(dt_s=0.02)
    s = _step(a, at_deg, 0.08, duration_s=0.2) + _step(a, 25.0, 3.0, duration_s=1.0)
    res = _detect(t, a, s)
    assert res.confirmed and res.onset_angle_deg == pytest.approx(25.0, abs=0.1)
    if counted:
        assert [round(ang) for ang, _ in res.precursors] == [5]
    else:
        assert res.precursors == ()
