"""Onset of bulk sliding in a tilting-box trace: pure functions on arrays.

The tilting box (IMSBC Appendix 2, 2.1) defines the angle of repose as the tilt at which
the material "just begins to slide in bulk". In a simulation this is read from the cargo's
mass centre in the BOX frame (x along the floor, y normal to it): the onset is the first
time the mass centre jumps downslope, judged by a displacement AND a velocity criterion,
both stated in particle diameters d (DESIGN.md, Experiments).

The mass centre often moves stick-slip (VALIDATION.md case 9): a first slip of a fraction
of d, a quiet stretch of a few degrees, then the bulk slide. A small displacement criterion
picks the first slip, a whole-d criterion the bulk slide, and the two can differ by 2 to
5 deg, so the criterion is part of the answer: :class:`Onset` carries the criteria used
and a ``sensitivity`` table of the angle under alternative displacement thresholds.

Angles are radians on input, degrees (named ``_deg``) on output; everything else is SI.
"""
from dataclasses import dataclass, field

import numpy as np

from ._checks import as_trace

# --- detector defaults, in one place -------------------------------------------------
# The two criteria were chosen on simulated tilts (issue 3; 2 deg/s, quick fidelity, the
# 96 x 32 mm box, ~380 particles, ~11 layers): before the bulk slide the mass centre
# creeps (compaction, elastic shift and - with Haff-Werner contacts, which cannot hold
# statically - contact creep) by 0.05-0.3 d over many degrees, and frictional beds show
# stick-slip: small slips of 0.05-0.2 d, then the bulk avalanche, which moves the mass
# centre by 0.5-1.5 d within a second or two.
# Displacement from the reference that counts as sliding [d]: 0.1 d is above the creep
# and single-layer slips of most beds seen, and below every bulk avalanche.
DEFAULT_DISPLACEMENT_D = 0.1
# Downslope mass-centre speed that must be exceeded at the onset [d/s]: 0.5 d/s (through
# the 0.5 s smoothing window, a jump of at least ~0.25 d) separates avalanches from creep,
# which runs at 0.001-0.03 d/s at 0.3-2 deg/s and stays below ~0.25 d/s even at the
# seed's 17.2 deg/s. The criterion is part of the answer: ``Onset.sensitivity`` reports
# the angle for other displacement thresholds, and the report shows it.
DEFAULT_VELOCITY_D_PER_S = 0.5
# ... or, whichever is lower, this much downslope motion per degree of tilt [d/deg]. At the
# Code's 0.3 deg/s a Haff-Werner bed slides in slow, viscous slips (seen on acetate at
# standard: 0.6 d within half a degree at 13 deg, 0.35 d/s) that a speed criterion alone
# misses, while creep runs at 0.01-0.05 d/deg; 0.5 d/deg is 0.15 d/s at 0.3 deg/s and
# 8.6 d/s at 17.2 deg/s (so it never replaces the speed criterion at fast tilts).
DEFAULT_RATE_D_PER_DEG = 0.5
# Tilt rates below this count as this when the per-degree criterion is formed [deg/s], so
# that a box at rest (before the tilt starts) does not make every motion an onset.
MIN_TILT_RATE_DEG_PER_S = 0.1
# Width of the centred least-squares window that smooths displacement and velocity [s].
# 0.5 s is 0.15 deg at 0.3 deg/s, below the 0.5 deg reading resolution of the test.
DEFAULT_SMOOTHING_WINDOW_S = 0.5
# The reference position is the mean mass centre over the first samples whose tilt is
# within this angle of the starting tilt [deg] (before any motion; a pre-tilt rest at the
# starting angle is included entirely).
DEFAULT_REFERENCE_WINDOW_DEG = 1.0
# Alternative displacement thresholds reported in ``Onset.sensitivity`` [d].
DEFAULT_SENSITIVITY_D = (0.02, 0.05, 0.1, 0.25, 0.5, 1.0)
DEFAULT_BULK_D = 1.0          # a slide is in bulk once the mass centre has moved this far [d]
PRECURSOR_MIN_D = 0.02        # an earlier slip counts as a precursor from this size on [d]
MAX_PRECURSORS = 20           # the precursors listed (the earliest first)
# Smallest number of samples a trace must have.
MIN_SAMPLES = 3


@dataclass(frozen=True)
class OnsetCriteria:
    """What counts as the onset of bulk sliding.

    displacement_d: downslope displacement of the mass centre from its reference [d]
    velocity_d_per_s: downslope mass-centre speed (smoothed) to exceed at the onset [d/s]
    rate_d_per_deg: ... or, if lower at that tilt rate, this speed per degree of tilt per
        second [d/deg]: the speed criterion is min(velocity_d_per_s, rate_d_per_deg *
        tilt rate)
    smoothing_window_s: width of the centred local linear fit giving the smoothed
        displacement and velocity [s]
    reference_window_deg: the reference is the mean mass centre over the first samples
        whose tilt is within this angle of the first sample's tilt [deg]; 0 = first sample
    sensitivity_d: alternative displacement thresholds for ``Onset.sensitivity`` [d]
    bulk_d: the displacement that confirms a slide in bulk [d]: the onset reported is the
        start of the slip during which the mass centre passes bulk_d (the Code's "just
        begins to slide in bulk"); earlier slips are precursors
    """
    displacement_d: float = DEFAULT_DISPLACEMENT_D
    velocity_d_per_s: float = DEFAULT_VELOCITY_D_PER_S
    rate_d_per_deg: float = DEFAULT_RATE_D_PER_DEG
    smoothing_window_s: float = DEFAULT_SMOOTHING_WINDOW_S
    reference_window_deg: float = DEFAULT_REFERENCE_WINDOW_DEG
    sensitivity_d: tuple = DEFAULT_SENSITIVITY_D
    bulk_d: float = DEFAULT_BULK_D

    def __post_init__(self):
        for name in ("displacement_d", "velocity_d_per_s", "smoothing_window_s",
                     "rate_d_per_deg", "bulk_d"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"OnsetCriteria.{name} must be a finite number > 0, "
                                 f"got {value!r}")
        if not (np.isfinite(self.reference_window_deg) and self.reference_window_deg >= 0):
            raise ValueError("OnsetCriteria.reference_window_deg must be a finite number "
                             f">= 0, got {self.reference_window_deg!r}")
        thresholds = tuple(float(v) for v in self.sensitivity_d)
        if not all(np.isfinite(v) and v > 0 for v in thresholds):
            raise ValueError("OnsetCriteria.sensitivity_d must hold finite numbers > 0, "
                             f"got {self.sensitivity_d!r}")
        object.__setattr__(self, "sensitivity_d", thresholds)

    def todict(self):
        return {"displacement_d": self.displacement_d,
                "velocity_d_per_s": self.velocity_d_per_s,
                "rate_d_per_deg": self.rate_d_per_deg,
                "smoothing_window_s": self.smoothing_window_s,
                "reference_window_deg": self.reference_window_deg,
                "sensitivity_d": list(self.sensitivity_d), "bulk_d": self.bulk_d}


@dataclass(frozen=True)
class Onset:
    """Result of :func:`detect_slide_onset`.

    found: whether both criteria were met
    onset_angle_deg, onset_time_s: the refined onset (None when not found); the angle is
        the magnitude of the tilt [deg]. When the slide reached ``criteria.bulk_d``
        (``confirmed``) it is the start of the slip that carried the mass centre there;
        otherwise the first slip's (and ``message`` says it is not confirmed)
    confirmed: True when the mass centre moved at least ``criteria.bulk_d`` downslope in
        a slip (a slide in bulk)
    first_slip_angle_deg: the onset of the first slip by the displacement and velocity
        criteria alone (the answer before the bulk confirmation; None when not found)
    precursors: ((angle_deg, size_d), ...): the slips of at least PRECURSOR_MIN_D before
        the confirmed slide, their start angle and how far each moved the mass centre
    detected_angle_deg, detected_time_s: the first sample at which both criteria held,
        before refinement (None when not found)
    refinement: how the onset was refined: "displacement_crossing", "velocity_rise" or ""
    max_angle_deg: the largest tilt magnitude reached in the trace [deg]
    max_displacement_d: the largest smoothed downslope displacement in the trace [d]
    criteria: the :class:`OnsetCriteria` used
    sensitivity: ((threshold_d, angle_deg or None), ...): the onset angle with the
        displacement criterion replaced by each threshold (same velocity criterion and
        refinement)
    message: one line for a report
    """
    found: bool
    onset_angle_deg: float | None
    onset_time_s: float | None
    detected_angle_deg: float | None
    detected_time_s: float | None
    refinement: str
    max_angle_deg: float
    max_displacement_d: float
    criteria: OnsetCriteria
    sensitivity: tuple = field(default=())
    message: str = ""
    confirmed: bool = False
    first_slip_angle_deg: float | None = None
    precursors: tuple = field(default=())

    def todict(self):
        out = {k: getattr(self, k) for k in (
            "found", "onset_angle_deg", "onset_time_s", "detected_angle_deg",
            "detected_time_s", "refinement", "max_angle_deg", "max_displacement_d",
            "message", "confirmed", "first_slip_angle_deg")}
        out["criteria"] = self.criteria.todict()
        out["sensitivity"] = [[thr, ang] for thr, ang in self.sensitivity]
        out["precursors"] = [[ang, size] for ang, size in self.precursors]
        return out


# --- input checks ---------------------------------------------------------------------


def _check_inputs(time_s, angle_rad, com_x_m, com_y_m, diameter_m, downslope):
    traces = {name: as_trace(name, v) for name, v in (
        ("time_s", time_s), ("angle_rad", angle_rad),
        ("com_x_m", com_x_m), ("com_y_m", com_y_m))}
    n = traces["time_s"].size
    for name, arr in traces.items():
        if arr.size != n:
            raise ValueError(f"{name} has {arr.size} samples but time_s has {n}")
    if n < MIN_SAMPLES:
        raise ValueError(f"time_s has {n} samples; at least {MIN_SAMPLES} are needed")
    if not np.all(np.diff(traces["time_s"]) > 0):
        raise ValueError("time_s must be strictly increasing")
    try:
        diameter = float(diameter_m)
    except (TypeError, ValueError):
        raise ValueError(f"diameter_m must be a number, got {diameter_m!r}") from None
    if not (np.isfinite(diameter) and diameter > 0):
        raise ValueError(f"diameter_m must be a finite number > 0, got {diameter_m!r}")
    if downslope not in (1, -1):
        raise ValueError(f"downslope must be +1 or -1, got {downslope!r}")
    return (traces["time_s"], traces["angle_rad"], traces["com_x_m"], traces["com_y_m"],
            diameter, int(downslope))


# --- smoothing --------------------------------------------------------------------------
def _local_linear_fit(time_s, values, window_s):
    """Centred local least-squares line through ``values`` over ``window_s`` [s].

    For each sample i the line is fitted to the samples with |t_j - t_i| <= window_s / 2,
    widened to include at least the neighbours i-1 and i+1 (so a window shorter than the
    sample spacing is a three-point fit; at the ends the window is one-sided). This is a
    first-order Savitzky-Golay filter for uneven sampling. Returns (value at t_i, slope),
    both shape (n,); the slope is in units of ``values`` per second.
    """
    n = time_s.size
    half = 0.5 * window_s
    idx = np.arange(n)
    lo = np.searchsorted(time_s, time_s - half, side="left")
    hi = np.searchsorted(time_s, time_s + half, side="right")      # exclusive
    lo = np.minimum(lo, np.maximum(idx - 1, 0))
    hi = np.maximum(hi, np.minimum(idx + 2, n))
    tc = time_s - time_s.mean()                                      # limit cancellation
    zero = np.zeros(1)
    c_t = np.concatenate((zero, np.cumsum(tc)))
    c_tt = np.concatenate((zero, np.cumsum(tc * tc)))
    c_x = np.concatenate((zero, np.cumsum(values)))
    c_tx = np.concatenate((zero, np.cumsum(tc * values)))
    m = (hi - lo).astype(float)
    s_t = c_t[hi] - c_t[lo]
    s_tt = c_tt[hi] - c_tt[lo]
    s_x = c_x[hi] - c_x[lo]
    s_tx = c_tx[hi] - c_tx[lo]
    var_t = s_tt - s_t * s_t / m
    slope = (s_tx - s_t * s_x / m) / var_t
    value = s_x / m + slope * (tc - s_t / m)
    return value, slope


def _reference_count(angle_rad, reference_window_deg):
    """Number of leading samples whose tilt is within the window of the first tilt."""
    inside = np.abs(angle_rad - angle_rad[0]) <= np.radians(reference_window_deg)
    outside = np.flatnonzero(~inside)
    return int(outside[0]) if outside.size else angle_rad.size


def downslope_motion(time_s, angle_rad, com_x_m, diameter_m, downslope=+1,
                     criteria=OnsetCriteria()):
    """Downslope displacement of the mass centre and its smoothed form and speed.

    time_s: (n,) sample times [s], strictly increasing
    angle_rad: (n,) tilt angle [rad] (selects the reference window)
    com_x_m: (n,) mass centre along the box floor, box frame [m]
    diameter_m: particle diameter d used as the unit [m]
    downslope: +1 or -1, the sign of the downslope direction along x
    criteria: :class:`OnsetCriteria` (smoothing and reference windows)

    Returns (raw_d, smooth_d, velocity_d_per_s), each shape (n,):
        raw_d = downslope * (x - x_ref) / d, with x_ref the mean of x over the reference
        window; smooth_d and velocity_d_per_s the centred local linear fit of raw_d and
        its slope [d/s]. Upslope motion is negative.
    """
    if not isinstance(criteria, OnsetCriteria):
        raise ValueError(f"criteria must be an OnsetCriteria, got {type(criteria).__name__}")
    time_s, angle_rad, com_x_m, _, diameter, downslope = _check_inputs(
        time_s, angle_rad, com_x_m, com_x_m, diameter_m, downslope)
    n_ref = _reference_count(angle_rad, criteria.reference_window_deg)
    x_ref = com_x_m[:max(n_ref, 1)].mean()
    raw_d = downslope * (com_x_m - x_ref) / diameter
    smooth_d, velocity = _local_linear_fit(time_s, raw_d, criteria.smoothing_window_s)
    return raw_d, smooth_d, velocity


# --- detection --------------------------------------------------------------------------
def _find_onset(time_s, raw_d, smooth_d, velocity, displacement_d, velocity_d_per_s):
    """Onset time [s] for one displacement threshold, or None.

    Detection: the first sample k with smooth_d > displacement_d and velocity >
    velocity_d_per_s. Refinement, within the jump (the contiguous run j0..j1 of samples
    with velocity above threshold that contains k):
      - "displacement_crossing": if the raw displacement was still at or below the
        threshold when the jump began (sample j0 - 1), the onset is where the raw
        displacement crosses the threshold during the jump, interpolated linearly between
        the last sample at or below it and the next. The raw trace is used because the
        smoothed one leads a sharp step by up to half the window.
      - "velocity_rise": if the displacement was already above the threshold before the
        jump (slow creep got there first), the onset is the start of the jump: where the
        smoothed velocity rose through its threshold, interpolated between j0 - 1 and j0.
        This can lead the true start by up to half the smoothing window.
    Returns (onset_time_s, detected_index, refinement) or None.
    """
    v_thr = np.broadcast_to(np.asarray(velocity_d_per_s, float), velocity.shape)
    fast = velocity > v_thr
    both = np.flatnonzero((smooth_d > displacement_d) & fast)
    if both.size == 0:
        return None
    k = int(both[0])
    t_on, refinement = _refine(time_s, raw_d, velocity, v_thr, fast, k, displacement_d)
    return t_on, k, refinement


def _jump(fast, k):
    """The contiguous run j0..j1 of fast samples that contains sample k."""
    j0 = k
    while j0 > 0 and fast[j0 - 1]:
        j0 -= 1
    j1 = k
    while j1 + 1 < fast.size and fast[j1 + 1]:
        j1 += 1
    return j0, j1


def _refine(time_s, raw_d, velocity, v_thr, fast, k, displacement_d):
    """The start (time [s], refinement) of the jump containing sample k, as
    :func:`_find_onset` describes it for the threshold ``displacement_d``."""
    j0, j1 = _jump(fast, k)
    start = max(j0 - 1, 0)
    above = np.flatnonzero(raw_d[k:j1 + 1] > displacement_d)
    if raw_d[start] <= displacement_d and above.size:
        e = k + int(above[0])                      # first raw sample above, in the jump
        below = np.flatnonzero(raw_d[start:e] <= displacement_d)
        m = start + int(below[-1])                 # last raw sample at or below, before e
        g0, g1 = raw_d[m] - displacement_d, raw_d[m + 1] - displacement_d
        t_on = time_s[m] + (time_s[m + 1] - time_s[m]) * (-g0) / (g1 - g0)
        return float(t_on), "displacement_crossing"
    return _rise_time(time_s, velocity, v_thr, j0), "velocity_rise"


def _rise_time(time_s, velocity, v_thr, j0):
    """When the smoothed speed rose through its threshold into the jump starting at sample
    j0 [s] (interpolated between j0 - 1 and j0; the first sample's time for j0 = 0)."""
    if j0 == 0:
        return float(time_s[0])
    g0, g1 = velocity[j0 - 1] - v_thr[j0 - 1], velocity[j0] - v_thr[j0]
    return float(time_s[j0 - 1] + (time_s[j0] - time_s[j0 - 1]) * (-g0) / (g1 - g0))


def _precursors(time_s, raw_d, velocity, v_thr, fast, end, angle_at, from_deg=0.0):
    """The slips (runs of fast samples) that end before sample ``end``, start at a tilt of
    at least ``from_deg`` [deg] and moved the mass centre at least PRECURSOR_MIN_D:
    ((start angle [deg], size [d]), ...). The detector passes its reference window: the
    bed's motion within it (the last of its settling as the tilt starts, a few hundredths
    of d at 0.0 deg, seen in every acetate filling at standard) is part of the reference
    position, not a slip."""
    out = []
    j = 0
    while j < end and len(out) < MAX_PRECURSORS:
        if fast[j]:
            j0, j1 = _jump(fast, j)
            if j1 >= end:
                break
            size = float(raw_d[j1] - raw_d[max(j0 - 1, 0)])
            start = angle_at(_rise_time(time_s, velocity, v_thr, j0))
            if size >= PRECURSOR_MIN_D and start >= from_deg:
                out.append((start, size))
            j = j1 + 1
        else:
            j += 1
    return tuple(out)


def detect_slide_onset(time_s, angle_rad, com_x_m, com_y_m, diameter_m, downslope=+1,
                       criteria=OnsetCriteria()):
    """Tilt angle at which the cargo begins to slide in bulk.

    time_s: (n,) sample times [s], strictly increasing, n >= 3
    angle_rad: (n,) tilt angle of the box floor from horizontal [rad]; its magnitude is
        reported, in degrees
    com_x_m: (n,) cargo mass centre along the box floor, box frame [m]
    com_y_m: (n,) cargo mass centre normal to the floor, box frame [m]; checked, not used
        by the criterion (a slide is a motion along the floor)
    diameter_m: particle diameter d, the unit of both criteria [m]
    downslope: +1 or -1, the sign of the downslope direction along x; upslope motion
        (e.g. the mass-centre jump when grains spill over the lower wall) never counts
    criteria: :class:`OnsetCriteria`, default ``OnsetCriteria()``

    Method: the downslope displacement s = downslope (x - x_ref) / d [d] is taken from a
    reference x_ref averaged over the first ``reference_window_deg`` of tilt; a centred
    local linear fit over ``smoothing_window_s`` gives its smoothed value and its speed v
    [d/s]. The onset is detected at the first sample where both the smoothed s exceeds
    ``displacement_d`` and v exceeds ``velocity_d_per_s``, then refined to the jump that
    carried it there (see ``_find_onset``): the interpolated crossing of the displacement
    threshold by the raw s, or the rise of v through its threshold if slow creep had
    already taken s over the threshold. The angle at the onset is interpolated in time.

    Returns :class:`Onset`; when nothing slides, found=False, onset_angle_deg=None and the
    message says "no onset up to X deg" with X = max_angle_deg. Raises ValueError naming
    the argument for unequal lengths, non-finite values, non-increasing time, fewer than
    3 samples, a diameter that is not > 0, or a downslope other than +1/-1.
    """
    if not isinstance(criteria, OnsetCriteria):
        raise ValueError(f"criteria must be an OnsetCriteria, got {type(criteria).__name__}")
    time_s, angle_rad, com_x_m, com_y_m, diameter, downslope = _check_inputs(
        time_s, angle_rad, com_x_m, com_y_m, diameter_m, downslope)
    raw_d, smooth_d, velocity = downslope_motion(time_s, angle_rad, com_x_m, diameter,
                                                 downslope, criteria)
    tilt_deg = np.degrees(np.abs(angle_rad))
    max_angle = float(tilt_deg.max())
    tilt_rate = np.maximum(np.abs(np.gradient(tilt_deg, time_s)), MIN_TILT_RATE_DEG_PER_S)
    v_thr = np.minimum(criteria.velocity_d_per_s, criteria.rate_d_per_deg * tilt_rate)
    max_disp = float(smooth_d.max())

    def angle_at(t):
        return float(np.interp(t, time_s, tilt_deg))

    sensitivity = []
    for thr in criteria.sensitivity_d:
        hit = _find_onset(time_s, raw_d, smooth_d, velocity, thr, v_thr)
        sensitivity.append((thr, None if hit is None else angle_at(hit[0])))

    hit = _find_onset(time_s, raw_d, smooth_d, velocity, criteria.displacement_d, v_thr)
    if hit is None:
        return Onset(found=False, onset_angle_deg=None, onset_time_s=None,
                     detected_angle_deg=None, detected_time_s=None, refinement="",
                     max_angle_deg=max_angle, max_displacement_d=max_disp,
                     criteria=criteria, sensitivity=tuple(sensitivity),
                     message=f"no onset up to {max_angle:.1f} deg")
    t_first, k, refinement = hit
    first = angle_at(t_first)
    criterion = (f"mass centre > {criteria.displacement_d:g} d downslope at > "
                 f"{criteria.velocity_d_per_s:g} d/s or {criteria.rate_d_per_deg:g} d/deg")
    # the bulk slide: the jump during which the mass centre passes bulk_d, refined as the
    # first slip is (its crossing of displacement_d, or the rise of its speed)
    fast = velocity > v_thr
    bulk = np.flatnonzero((smooth_d > max(criteria.bulk_d, criteria.displacement_d)) & fast)
    if bulk.size == 0:
        return Onset(found=True, onset_angle_deg=first, onset_time_s=t_first,
                     detected_angle_deg=float(tilt_deg[k]), detected_time_s=float(time_s[k]),
                     refinement=refinement, max_angle_deg=max_angle,
                     max_displacement_d=max_disp, criteria=criteria,
                     sensitivity=tuple(sensitivity), confirmed=False,
                     first_slip_angle_deg=first,
                     message=(f"onset at {first:.1f} deg ({criterion}), not confirmed: "
                              f"the mass centre moved {max_disp:.2f} d, less than the "
                              f"{criteria.bulk_d:g} d of a slide in bulk, up to "
                              f"{max_angle:.1f} deg"))
    kb = int(bulk[0])
    t_on, refinement = _refine(time_s, raw_d, velocity, v_thr, fast, kb,
                               criteria.displacement_d)
    angle = angle_at(t_on)
    precursors = _precursors(time_s, raw_d, velocity, v_thr, fast, _jump(fast, kb)[0],
                             angle_at, from_deg=criteria.reference_window_deg)
    extra = (f"; {len(precursors)} earlier slip{'s' if len(precursors) > 1 else ''} from "
             f"{precursors[0][0]:.1f} deg" if precursors else "")
    return Onset(found=True, onset_angle_deg=angle, onset_time_s=t_on,
                 detected_angle_deg=float(tilt_deg[kb]), detected_time_s=float(time_s[kb]),
                 refinement=refinement, max_angle_deg=max_angle,
                 max_displacement_d=max_disp, criteria=criteria,
                 sensitivity=tuple(sensitivity), confirmed=True,
                 first_slip_angle_deg=first, precursors=precursors,
                 message=(f"onset at {angle:.1f} deg ({criterion}; the slide reached "
                          f"{criteria.bulk_d:g} d{extra})"))
