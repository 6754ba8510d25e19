"""IMSBC regulation: bands, dh limits, intervals, borderline, scope — table-driven at edges."""

import dataclasses
import json
import math

import pytest
from scipy.stats import t as student_t

from imsbc_tool.regulation import (
    Classification, band_of, classify, constants as C, dh_limit, group_statement,
    interval95, tilting_box_scope,
)

Z = C.CI_Z_95


def std_for_half_width(h):
    """std giving a normal (1.96) half-width h [deg]."""
    return h / Z


# --- bands at every edge --------------------------------------------------------------

@pytest.mark.parametrize("angle, band", [
    (0, "le30"), (0.0, "le30"), (29.99, "le30"), (30.0, "le30"), (30, "le30"),
    (30.01, "30to35"), (34.99, "30to35"), (35.0, "30to35"), (35.01, "gt35"),
    (90, "gt35"), (90.0, "gt35"),
])
def test_band_edges(angle, band):
    r = classify(angle)
    assert r.band == band
    assert band_of(float(angle)) == band
    assert r.provision == C.PROVISION_TEXT[band]
    assert not r.borderline
    assert r.bands_in_interval == (band,)
    assert r.conservative_band == band
    assert r.ci95_deg is None and r.interval_method is None and r.interval_factor is None


def test_band_edge_roundoff_tolerance():
    assert band_of(30.0 + 1e-12) == "le30"          # round-off counts as on the edge
    assert band_of(35.0 + 1e-12) == "30to35"
    assert band_of(30.0 + 1e-6) == "30to35"         # a real excess does not


@pytest.mark.parametrize("band, words", [
    ("le30", ["flow freely like grain", "provisions applicable to the stowage of grain "
              "cargoes", "International Grain Code", "density of the cargo", "bin bulkheads",
              "stability effect of free cargo surfaces"]),
    ("30to35", ["B/10", "1.5 m", "trimming equipment approved by the competent authority",
                "unevenness"]),
    ("gt35", ["B/10", "2 m", "trimming equipment approved by the competent authority",
              "unevenness"]),
    ("not_applicable", ["ohesive", "Not applicable", "do not apply"]),
])
def test_provision_wording(band, words):
    for w in words:
        assert w in C.PROVISION_TEXT[band]
    assert "5.3" not in C.PROVISION_TEXT[band]       # paragraph numbers are unconfirmed


# --- dh limits --------------------------------------------------------------------------

@pytest.mark.parametrize("angle, beam, dh", [
    (30.0, 10.0, None), (30.0, 20.0, None), (20.0, 50.0, None),      # Grain Code governs
    (30.01, 10.0, 1.0), (35.0, 10.0, 1.0), (35.01, 10.0, 1.0), (90.0, 10.0, 1.0),
    (32.0, 14.0, 1.4), (32.0, 15.0, 1.5), (32.0, 16.0, 1.5), (32.0, 20.0, 1.5),
    (40.0, 15.0, 1.5), (40.0, 19.0, 1.9), (40.0, 20.0, 2.0), (40.0, 21.0, 2.0),
    (40.0, 60.0, 2.0), (32.0, 60.0, 1.5), (40.0, 0.5, 0.05),
    (32.0, None, None), (40.0, None, None),
])
def test_dh_limit(angle, beam, dh):
    r = classify(angle, beam_m=beam)
    assert r.dh_limit_m == pytest.approx(dh) if dh is not None else r.dh_limit_m is None
    assert r.beam_m == (None if beam is None else float(beam))


def test_dh_limit_function():
    assert dh_limit("30to35", 20) == 1.5
    assert dh_limit("gt35", 20) == 2.0
    assert dh_limit("le30", 20) is None
    assert dh_limit("not_applicable", 20) is None
    assert dh_limit("gt35", None) is None
    with pytest.raises(ValueError, match="band"):
        dh_limit("gt40", 20)


# --- intervals --------------------------------------------------------------------------

def test_interval_normal():
    r = classify(32.0, std_deg=1.0)
    assert r.interval_method == "normal_1.96_std"
    assert r.interval_factor == 1.96
    assert r.ci95_deg == pytest.approx((32.0 - 1.96, 32.0 + 1.96))


@pytest.mark.parametrize("n", [2, 3, 4, 10, 30])
def test_interval_student_t(n):
    r = classify(32.0, std_deg=0.5, n=n)
    half = student_t.ppf(0.975, n - 1) * 0.5 / math.sqrt(n)
    assert r.interval_method == "student_t_mean"
    assert r.n == n
    assert r.ci95_deg == pytest.approx((32.0 - half, 32.0 + half))
    assert r.interval_factor * 0.5 == pytest.approx(half)


def test_interval_n_without_std_is_recorded_only():
    r = classify(32.0, n=3)
    assert r.n == 3 and r.ci95_deg is None and not r.borderline


def test_interval_clipped_to_0_90():
    assert classify(0.0, std_deg=1.0).ci95_deg == pytest.approx((0.0, 1.96))
    assert classify(90.0, std_deg=1.0).ci95_deg == pytest.approx((88.04, 90.0))
    (lo, hi), _, _ = interval95(1.0, 10.0)
    assert lo == 0.0


def test_student_t_few_fillings_wider_than_normal_many_narrower():
    # n = 3: t/sqrt(3) = 2.48 > 1.96; n = 10: 0.72 < 1.96
    assert classify(31.0, std_deg=0.45, n=3).borderline         # 31 - 1.12 < 30
    assert not classify(31.0, std_deg=0.45).borderline           # 31 - 0.88 > 30
    assert classify(31.0, std_deg=1.0).borderline                # 31 - 1.96 < 30
    assert not classify(31.0, std_deg=1.0, n=10).borderline      # 31 - 0.72 > 30


# --- borderline -------------------------------------------------------------------------

@pytest.mark.parametrize("angle, half, borderline, bands", [
    (29.5, 0.5, False, ("le30",)),                 # [29, 30]: touches 30 from below
    (30.0, 0.1, True, ("le30", "30to35")),         # [29.9, 30.1]
    (30.5, 0.5, True, ("le30", "30to35")),         # [30, 31]: 30.0 is le30
    (30.51, 0.5, False, ("30to35",)),              # [30.01, 31.01]
    (29.0, 0.99, False, ("le30",)),                # [28.01, 29.99]
    (29.0, 1.01, True, ("le30", "30to35")),        # [27.99, 30.01]
    (34.5, 0.5, False, ("30to35",)),               # [34, 35]: touches 35 from below
    (35.0, 0.1, True, ("30to35", "gt35")),         # [34.9, 35.1]
    (35.5, 0.5, True, ("30to35", "gt35")),         # [35, 36]
    (35.51, 0.5, False, ("gt35",)),                # [35.01, 36.01]
    (32.5, 2.6, True, ("le30", "30to35", "gt35")),  # [29.9, 35.1]
    (32.5, 2.5, True, ("le30", "30to35")),         # [30, 35]: 30.0 is le30, 35.0 is not gt35
    (32.51, 2.5, True, ("30to35", "gt35")),        # [30.01, 35.01]: 35.01 is gt35
    (32.5, 2.49, False, ("30to35",)),              # [30.01, 34.99]
    (33.0, 0.0, False, ("30to35",)),               # zero spread
    (30.0, 0.0, False, ("le30",)),
])
def test_borderline(angle, half, borderline, bands):
    r = classify(angle, std_deg=std_for_half_width(half))
    assert r.borderline is borderline
    assert r.bands_in_interval == bands
    assert r.conservative_band == bands[0]
    assert r.band in bands
    assert r.band == band_of(angle)


@pytest.mark.parametrize("angle, half, beam, band, cons, dh, cons_dh", [
    (30.0, 0.1, 20.0, "le30", "le30", None, None),
    (30.1, 0.2, 20.0, "30to35", "le30", 1.5, None),
    (35.1, 0.2, 20.0, "gt35", "30to35", 2.0, 1.5),
    (35.0, 0.2, 20.0, "30to35", "30to35", 1.5, 1.5),
    (32.5, 3.0, 20.0, "30to35", "le30", 1.5, None),
    (36.0, 0.5, 20.0, "gt35", "gt35", 2.0, 2.0),     # not borderline
])
def test_conservative_band_is_lower(angle, half, beam, band, cons, dh, cons_dh):
    r = classify(angle, std_deg=std_for_half_width(half), beam_m=beam)
    assert r.band == band
    assert r.conservative_band == cons
    assert r.dh_limit_m == dh
    assert r.conservative_dh_limit_m == cons_dh
    assert r.conservative_provision.endswith(C.PROVISION_TEXT[cons])
    if r.borderline:
        assert r.conservative_provision.startswith("Borderline")
        assert "flow more freely" in r.conservative_provision
        assert r.provision == C.PROVISION_TEXT[band]     # the measured band's own provision
    else:
        assert r.conservative_provision == r.provision


# --- cohesive ---------------------------------------------------------------------------

@pytest.mark.parametrize("angle, std, beam", [
    (40.0, None, None), (30.0, 0.5, 20.0), (None, None, 20.0), (35.0, 5.0, 10.0),
])
def test_cohesive_not_applicable(angle, std, beam):
    r = classify(angle, std_deg=std, beam_m=beam, cohesive=True)
    assert r.band == "not_applicable"
    assert r.cohesive is True
    assert "do not apply" in r.provision and "Not applicable" in r.provision
    assert r.dh_limit_m is None and r.conservative_dh_limit_m is None
    assert r.borderline is False
    assert r.bands_in_interval == ()
    assert r.conservative_band is None
    assert r.ci95_deg is None


# --- bad inputs -------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    (dict(angle_deg=float("nan")), r"angle_deg must be finite, got nan"),
    (dict(angle_deg=float("inf")), r"angle_deg must be finite"),
    (dict(angle_deg=-1), r"angle_deg must be within 0\.\.90 deg, got -1"),
    (dict(angle_deg=-1e-9), r"angle_deg must be within"),
    (dict(angle_deg=91), r"angle_deg must be within 0\.\.90 deg, got 91"),
    (dict(angle_deg=90.0001), r"angle_deg must be within"),
    (dict(angle_deg=None), r"angle_deg must be a real number"),
    (dict(angle_deg="30"), r"angle_deg must be a real number, got '30'"),
    (dict(angle_deg=True), r"angle_deg must be a real number"),
    (dict(angle_deg=32, std_deg=-1), r"std_deg must be >= 0 deg, got -1"),
    (dict(angle_deg=32, std_deg=float("nan")), r"std_deg must be finite"),
    (dict(angle_deg=32, beam_m=0), r"beam_m .* must be > 0 m, got 0"),
    (dict(angle_deg=32, beam_m=-5.0), r"beam_m .* must be > 0 m, got -5\.0"),
    (dict(angle_deg=32, beam_m=float("inf")), r"beam_m must be finite"),
    (dict(angle_deg=32, beam_m=0, cohesive=True), r"beam_m"),
    (dict(angle_deg=32, std_deg=1, n=1), r"n \(number of fillings\) must be an integer >= 2, got 1"),
    (dict(angle_deg=32, std_deg=1, n=0), r"n \(number of fillings\)"),
    (dict(angle_deg=32, std_deg=1, n=3.0), r"n \(number of fillings\) must be an integer >= 2, got 3\.0"),
    (dict(angle_deg=32, std_deg=1, n=True), r"n \(number of fillings\)"),
    (dict(angle_deg=32, n=1), r"n \(number of fillings\)"),
    (dict(angle_deg=32, cohesive="no"), r"cohesive must be True or False, got 'no'"),
    (dict(angle_deg=32, cohesive=None), r"cohesive must be True or False"),
    (dict(angle_deg=float("nan"), cohesive=True), r"angle_deg must be finite"),
])
def test_bad_inputs(kwargs, match):
    with pytest.raises(ValueError, match=match):
        classify(**kwargs)


def test_numpy_scalars_accepted():
    np = pytest.importorskip("numpy")
    r = classify(np.float64(32.0), std_deg=np.float32(0.5), beam_m=np.float64(20.0),
                 cohesive=np.bool_(False), n=np.int64(3))
    assert r.band == "30to35" and r.n == 3 and type(r.n) is int
    assert type(r.angle_deg) is float and type(r.std_deg) is float
    json.dumps(r.todict())


# --- results are data -------------------------------------------------------------------

@pytest.mark.parametrize("kwargs", [
    dict(angle_deg=32.0), dict(angle_deg=30.0, std_deg=0.2, beam_m=20.0, n=5),
    dict(angle_deg=None, cohesive=True), dict(angle_deg=35.0, std_deg=0.3, beam_m=12.0),
])
def test_todict_json_roundtrip(kwargs):
    r = classify(**kwargs)
    d = r.todict()
    s = json.dumps(d)
    back = json.loads(s)
    assert back == d
    assert all(isinstance(v, (str, int, float, bool, list, type(None))) for v in d.values())
    assert Classification.fromdict(back) == r
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.band = "gt35"


def test_fromdict_rejects_unknown_keys():
    d = classify(32.0).todict()
    d["extra"] = 1
    with pytest.raises(ValueError, match="unknown keys"):
        Classification.fromdict(d)


# --- tilting box scope ------------------------------------------------------------------

@pytest.mark.parametrize("d_mm, cohesive, in_scope, words", [
    (0.1, False, True, ["In scope", "< 10 mm"]),
    (3.0, False, True, ["In scope"]),
    (9.99, False, True, ["In scope"]),
    (10.0, False, False, ["Out of scope", "not less than 10 mm"]),
    (10.01, False, False, ["Out of scope"]),
    (50.0, False, False, ["Out of scope"]),
    (3.0, True, False, ["Out of scope", "cohesive"]),
    (20.0, True, False, ["cohesive", "not less than 10 mm"]),
])
def test_tilting_box_scope(d_mm, cohesive, in_scope, words):
    ok, reason = tilting_box_scope(d_mm, cohesive)
    assert ok is in_scope
    for w in words:
        assert w in reason


@pytest.mark.parametrize("d_mm, cohesive, match", [
    (0.0, False, r"diameter_mm must be > 0 mm, got 0\.0"),
    (-1, False, r"diameter_mm must be > 0 mm"),
    (float("nan"), False, r"diameter_mm must be finite"),
    (3.0, "yes", r"cohesive must be True or False"),
])
def test_tilting_box_scope_bad(d_mm, cohesive, match):
    with pytest.raises(ValueError, match=match):
        tilting_box_scope(d_mm, cohesive)


# --- groups and constants ---------------------------------------------------------------

@pytest.mark.parametrize("group, dry_warning", [
    ("A", True), ("A and B", True), ("B", False), ("C", False),
])
def test_group_statement(group, dry_warning):
    text = group_statement(group)
    assert (C.DRY_ONLY_LIMITATION in text) is dry_warning
    assert text.endswith(C.GROUP_TEXT[group])
    if dry_warning:
        assert text.startswith("LIMITATION")
        for w in ("dry", "TML", "flow moisture point", "moisture"):
            assert w in text


@pytest.mark.parametrize("group", ["D", "a", "", None, "A+B"])
def test_group_statement_bad(group):
    with pytest.raises(ValueError, match="group must be one of"):
        group_statement(group)


def test_constants():
    assert C.BAND_EDGES_DEG == (30.0, 35.0)
    assert (C.TRIM_DH_CAP_30TO35_M, C.TRIM_DH_CAP_GT35_M, C.TRIM_BEAM_FRACTION) == (1.5, 2.0, 0.1)
    assert (C.GRAIN_SHIFT_FILLED_DEG, C.GRAIN_SHIFT_PARTLY_FILLED_DEG) == (15.0, 25.0)
    assert (C.GRAIN_HEEL_MAX_DEG, C.GRAIN_RESIDUAL_AREA_MIN_M_RAD, C.GRAIN_GM_MIN_M) == (
        12.0, 0.075, 0.30)
    assert (C.TILT_MAX_PARTICLE_SIZE_MM, C.TILT_RATE_DEG_PER_S, C.TILT_RANGE_MIN_DEG,
            C.TILT_READ_RESOLUTION_DEG) == (10.0, 0.3, 50.0, 0.5)
    assert set(C.GROUPS) == {"A", "B", "C", "A and B"}
    for name in C.UNCONFIRMED:
        assert hasattr(C, name)
    assert C.CONE_TO_TILT_CONVERSION is None


def test_an_out_of_scope_size_says_which_size_it_is():
    """Iron ore pellets (12 mm +- 15 %): the size held against the Code's 10 mm is the
    largest particles', 12 x (1 + 3 x 0.15) = 17.4 mm, and the reason says so beside the
    declared 12 mm (a reviewer found "17.4 mm" unexplained)."""
    from imsbc_tool import api
    a = api.assess("materials/iron_ore_pellets.yaml", tests=["tilt"], jobs=1)
    reason = a.results["tilt"]["reason"]
    assert "17.4 mm is not less than 10 mm" in reason
    assert "the mean 12 mm plus 3 standard deviations (0.15 of the mean)" in reason
