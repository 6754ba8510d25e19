"""Sway and heave of a partly filled, closed tank (seed section 5.1-5.2).

The seed's tank, 192 x 64 mm (the regulatory cross-section at scale 0.32; with
``fidelity.tank_length_d`` that many grain diameters long instead), closed by a lid of
wall particles, is filled to ``fill_fraction`` of its height by the tilting box's
protocol (pour, settle, strike off at the fill height, settle) and shaken in the container
frame: the tank's displacement along sway (x) or heave (y) is n sin(2 pi f t), ramped in
over RAMP_CYCLES cycles. The response is the amplitude of the mass centre's oscillation
relative to the tank after the ramp, in particle diameters. Each frequency is an
independent run (a task for an executor).

With ``fidelity.dimension == 3`` the tank is the same cross-section in depth, as the
tilting box is (:func:`.tilting_box.in_depth`): a periodic slab of ``fidelity.depth_d``
mean diameters, or closed by front and back walls (``fidelity.side_walls``). The motion
and the response are the same: sway along x, heave along y, the mass centre's x and y.
"""
import json
import math
import threading
import time
from concurrent.futures import Future
from dataclasses import asdict, dataclass, field

import numpy as np

from ..analysis import response_amplitude
from ..engine import Simulation
from ..constants import STANDARD_GRAVITY
from ..engine.config import O_COM_X, O_COM_Y, O_TIME
from ..fidelity import PACKING_ROW_HEIGHT, stiffness_scale_for, stiffness_scale_for_impact
from ..scenes import material_contact
from ..scenes.box import SEED_TANK_SCALE, Box
from ..scenes.motions import Harmonic
from ..scenes.packing import fill_box

RAMP_CYCLES = 2.0             # smooth ramp-in of the excitation [cycles]
MEASURE_CYCLES = 4            # whole cycles measured after the ramp
SAMPLES_PER_CYCLE = 40        # mass-centre samples per cycle
DOMAIN_MARGIN_D = 4.0
# A bed shallower than this many grain layers is a few rattling grains, not a bulk cargo
# whose free surface can form waves: the search is not run and the report says why.
MIN_BED_LAYERS = 6.0
# Overlap guard / d while shaking. Above Gamma = 1 the bed lands on the floor (heave) or
# against the end walls (sway) once per cycle, and the landing of a whole column at up to
# A w ~ 1 m/s overlaps the softened contacts far more than its weight does; stiffening
# enough to keep such landings under 2 % d would need nearly the real modulus and a ten
# times shorter step. The onset of take-off or sliding, which sets the critical frequency,
# happens before any landing, so landings are allowed to overlap up to 10 % d here.
SHAKE_OVERLAP_GUARD = 0.10
LANDING_OVERLAP_BOUND = 0.05   # the stiffness keeps a column's landing under half of it


@dataclass(frozen=True)
class ShakeRun:
    """One frequency: the response (see :mod:`analysis.response`) and the trace
    (time_s, com_x_m, com_y_m) relative to the tank."""
    axis: str
    frequency_hz: float
    amplitude_m: float
    particles: int
    response_d: float
    response_vertical_d: float
    runtime_s: float
    trace: dict = field(repr=False, default_factory=dict)

    def summary(self):
        d = asdict(self)
        d.pop("trace")
        return d


def tank(scale=SEED_TANK_SCALE, wall_diameter_m=3e-3):
    """The seed's closed tank's cross-section (192 x 64 mm at scale 0.32), 2D."""
    return Box.regulatory(scale, wall_diameter_m, lid=True)


def tank_for(material, fidelity):
    """The closed tank for ``material`` at ``fidelity``: the 2D cross-section (the seed's
    192 x 64 mm, or ``fidelity.tank_length_d`` grain diameters long,
    :meth:`~imsbc_tool.fidelity.Fidelity.tank_scale_for`) with wall particles of the mean
    diameter, or in 3D that cross-section in depth (a
    :class:`~imsbc_tool.scenes.box.Slab` or :class:`~imsbc_tool.scenes.box.WalledBox`;
    ValueError for a slab too shallow for the material's largest particles)."""
    from .tilting_box import in_depth
    return in_depth(tank(fidelity.tank_scale_for(material.diameter_m), material.diameter_m),
                    material, fidelity)


def shake_stiffness_scale(material, fidelity, amplitude_m, frequency_hz, fill_fraction):
    """Stiffness scale for shaking at this amplitude [m] and frequency [Hz]: the bed's
    weight grows with the container's peak acceleration, (1 + Gamma) g, and above
    Gamma = 1 a column of the bed lands once per cycle at up to the tank's peak speed
    A w; the contacts must take both within the overlap bounds."""
    d = material.diameter_m
    bed = tank_for(material, fidelity).height_m * fill_fraction
    load = 1.0 + gamma(amplitude_m, frequency_hz)
    rows = bed / (PACKING_ROW_HEIGHT * d)
    column_kg = rows * material.density_kg_per_m3 * math.pi * d ** 3 / 6.0
    return max(stiffness_scale_for(material, fidelity.overlap_bound, bed * load),
               stiffness_scale_for_impact(material, column_kg,
                                          amplitude_m * 2 * math.pi * frequency_hz,
                                          LANDING_OVERLAP_BOUND))


def fill_tank(material, fidelity, fill_fraction, seed, stiffness_scale):
    """The tank filled to ``fill_fraction`` of its height (the tilting box's protocol),
    settled with contacts softened by ``stiffness_scale``: a Packing."""
    if not 0.05 <= fill_fraction <= 0.95:
        raise ValueError(f"fill_fraction = {fill_fraction!r}: must be within 0.05..0.95")
    box = tank_for(material, fidelity)
    cc, model = material_contact(material, stiffness_scale, **fidelity.contact_options())
    return fill_box(box, material.sizes, cc.density_kg_per_m3, model,
                    np.random.default_rng(seed), strike_height_m=fill_fraction * box.height_m,
                    **fidelity.engine_options())


class SharedFills:
    """The beds filled for one assessment, by their arguments: its sway and heave
    searches shake the same bed (the same tank, seed and contacts), filled once. A search
    that asks while the other search's driver thread is filling the same bed waits for
    that packing; a fill that fails is not kept (each caller gets its error). The packing
    is shared: a Simulation copies the positions it starts from, so nothing changes it.
    One instance lives as long as one assessment, so rows of a trade study (one process)
    each fill their own bed and their runtimes stay comparable."""

    def __init__(self):
        self._filled = {}
        self._lock = threading.Lock()

    def fill(self, material, fidelity, fill_fraction, seed, stiffness_scale):
        """:func:`fill_tank` of these arguments, computed once."""
        from ..storage import material_key
        key = json.dumps([material_key(material), fidelity.todict(), float(fill_fraction),
                          int(seed), float(stiffness_scale)], sort_keys=True, default=str)
        with self._lock:
            future = self._filled.get(key)
            mine = future is None
            if mine:
                future = self._filled[key] = Future()
        if not mine:
            return future.result()
        try:
            packing = fill_tank(material, fidelity, fill_fraction, seed, stiffness_scale)
        except BaseException as exc:
            with self._lock:
                del self._filled[key]
            future.set_exception(exc)
            raise
        future.set_result(packing)
        return packing


def _tank_simulation(packing, cc, model, box, kinematics, fidelity):
    """The closed tank's Simulation of a settled ``packing``, shaken by ``kinematics``."""
    return Simulation(packing.positions_m, packing.radii_m, cc.density_kg_per_m3, model,
                      box.walls(), domain_m=box.domain(DOMAIN_MARGIN_D * cc.diameter_m),
                      kinematics=kinematics, escape="error", period_z_m=box.period_z_m,
                      **{**fidelity.engine_options(),
                         "overlap_max": max(fidelity.overlap_guard, SHAKE_OVERLAP_GUARD)})


def _recorder(rows):
    """An observer appending (time_s, com_x_m, com_y_m) of each chunk to ``rows``."""
    def record(sim, obs):
        rows.append((obs[O_TIME], obs[O_COM_X], obs[O_COM_Y]))
    return record


@dataclass(frozen=True)
class ShakeScene:
    """What one shake run starts from (:func:`shake_scene`): the tank ``box``, the
    stiffness scale, the settled ``packing``, the contact constants ``cc`` and ``model``,
    the ``motion`` (:class:`~imsbc_tool.scenes.motions.Harmonic`), the shaken time
    ``duration_s`` [s] (ramp and measured cycles) and the engine's ``sim``."""
    box: object
    stiffness_scale: float
    packing: object
    cc: object
    model: object
    motion: object
    duration_s: float
    sim: object


def shake_scene(material, fidelity, axis, frequency_hz, amplitude_m=0.10, fill_fraction=0.5,
                seed=0, measure_cycles=MEASURE_CYCLES, packing=None):
    """The tank of one :func:`shake` run, filled (``packing`` None: by :func:`fill_tank`
    at this run's stiffness and ``seed``) and ready to run: a :class:`ShakeScene`. The
    export to LAMMPS (:mod:`imsbc_tool.export.lammps`) writes the same scene."""
    box = tank_for(material, fidelity)
    scale = shake_stiffness_scale(material, fidelity, amplitude_m, frequency_hz, fill_fraction)
    if packing is None:
        packing = fill_tank(material, fidelity, fill_fraction, seed, scale)
    cc, model = material_contact(material, scale, **fidelity.contact_options())
    motion = Harmonic(axis, amplitude_m=amplitude_m, frequency_hz=frequency_hz,
                      ramp_cycles=RAMP_CYCLES)
    period = 1.0 / frequency_hz
    duration = (RAMP_CYCLES + measure_cycles) * period
    sim = _tank_simulation(packing, cc, model, box, motion.kinematics(duration + period),
                           fidelity)
    return ShakeScene(box, scale, packing, cc, model, motion, duration, sim)


def sample_steps(frequency_hz, dt_s):
    """Steps between two mass-centre samples of a shake run [-]: SAMPLES_PER_CYCLE a cycle
    at the time step ``dt_s`` [s], at least one."""
    period = 1.0 / frequency_hz
    return max(int(round(period / SAMPLES_PER_CYCLE / dt_s)), 1)


def shake_response(time_s, com_x_m, com_y_m, diameter_m, frequency_hz,
                   measure_cycles=MEASURE_CYCLES):
    """The response of one shake run (:class:`~imsbc_tool.analysis.response.Response`)
    from its mass-centre trace relative to the tank (times [s], positions [m], arrays of
    one length): :func:`~imsbc_tool.analysis.response_amplitude` over ``measure_cycles``
    whole cycles after the RAMP_CYCLES ramp. The tool's runs and a LAMMPS run read back
    (:mod:`imsbc_tool.export.lammps_import`) both go through this function."""
    period = 1.0 / frequency_hz
    return response_amplitude(time_s, com_x_m, com_y_m, diameter_m, frequency_hz,
                              start_s=RAMP_CYCLES * period, cycles=measure_cycles)


def shake(material, fidelity, axis, frequency_hz, amplitude_m=0.10, fill_fraction=0.5, seed=0,
          measure_cycles=MEASURE_CYCLES, packing=None):
    """Shake the filled tank at one frequency; returns a :class:`ShakeRun`. ``packing``:
    a bed from :func:`fill_tank` to start from (filled with at least this run's
    stiffness, so it only settles further); filled here when None."""
    t0 = time.perf_counter()
    scene = shake_scene(material, fidelity, axis, frequency_hz, amplitude_m, fill_fraction,
                        seed, measure_cycles, packing)
    sim = scene.sim
    first = sim.observe()
    rows = [(0.0, first[O_COM_X], first[O_COM_Y])]
    chunk = sample_steps(frequency_hz, sim.dt)
    sim.run(chunk, _recorder(rows), t_end_s=scene.duration_s + chunk * sim.dt)   # one past
    tr = np.array(rows)
    resp = shake_response(tr[:, 0], tr[:, 1], tr[:, 2], material.diameter_m, frequency_hz,
                          measure_cycles)
    return ShakeRun(axis=axis, frequency_hz=float(frequency_hz), amplitude_m=float(amplitude_m),
                    particles=len(scene.packing.radii_m), response_d=resp.response_d,
                    response_vertical_d=resp.response_vertical_d,
                    runtime_s=time.perf_counter() - t0,
                    trace={"time_s": tr[:, 0], "com_x_m": tr[:, 1], "com_y_m": tr[:, 2]})


def gamma(amplitude_m, frequency_hz, gravity=STANDARD_GRAVITY):
    """Dimensionless peak acceleration A (2 pi f)^2 / g."""
    return amplitude_m * (2.0 * math.pi * frequency_hz) ** 2 / gravity


def frequency_for_gamma(amplitude_m, gamma_value, gravity=STANDARD_GRAVITY):
    """The frequency [Hz] at which an amplitude ``amplitude_m`` [m] reaches the peak
    acceleration gamma_value g: sqrt(gamma_value g / A) / (2 pi) (the inverse of gamma)."""
    return math.sqrt(gamma_value * gravity / amplitude_m) / (2.0 * math.pi)


# --- the critical-frequency search ----------------------------------------------------
SEED_FIGURE_FREQUENCIES_HZ = (0.2, 0.5, 1.0, 1.5, 2.0)   # the seed's figures 5 and 7
# the coarse sweep: the seed's frequencies (their traces are kept for the report) and on
# to 3 Hz, where A (2 pi f)^2 / g = 3.6 at A = 0.1 m
COARSE_HZ = SEED_FIGURE_FREQUENCIES_HZ + (2.5, 3.0)
DEFAULT_F_MIN_HZ = COARSE_HZ[0]
DEFAULT_F_MAX_HZ = COARSE_HZ[-1]
# Response that counts as the onset [d] (half peak-to-peak of the mass centre relative to
# the tank). Heave: the bed's take-off; the vertical response is 0.01-0.03 d below
# Gamma = 1 (contact elasticity) and rises through 0.1 d at Gamma ~ 1.03 (the single
# inelastic mass: 0.17 d at Gamma = 1.05). Sway: the horizontal response grows smoothly to
# ~0.5 d as the surface layers move and the contacts creep, then jumps by an order of
# magnitude (2.7 d, then 13 d) when the bed slides as a whole (seen on acetate at
# standard); 1 d lies in that jump.
DEFAULT_THRESHOLD_D = {"heave": 0.1, "sway": 1.0}
# The sway anchor of an anchored search [deg]: Gamma = tan of this angle. The searches run
# beside the tilt, before its angle is known, so the anchor is a stated angle, not the
# cargo's: the bundled materials' sway crossings (0.88 to 1.18 Hz at A = 0.1 m, Gamma /
# tan(angle of repose) 0.96 to 1.02 in the committed reports) lie within 20 % of the 1.076
# Hz of 25 deg: two steps out from a -+ 5 % pair at most, one from quick's -+ 10 %.
SWAY_ANCHOR_ANGLE_DEG = 25.0
# The first pair of an anchored heave search: Gamma = 1's frequency and one final bracket
# (the search's tolerance) above it. A bed cannot take off below Gamma = 1 (the single
# inelastic mass; the bed's vertical response there is 0.01-0.03 d, contact elasticity,
# against the 0.1 d threshold), and the crossing lies 1-2 % above it in frequency (1.59 to
# 1.61 Hz against 1.576 Hz for acetate, glass and wheat in the committed reports, A = 0.1
# m), inside quick's 0.06 Hz (3.8 %): the pair brackets it with the lower point on the
# physics' bound, and is then the final bracket, one round of two runs. (It was the anchor
# and 5 % above, whose bracket needed one more run: reports/trade/*_quick_heave_pair/.)
# Should the bed respond above the threshold at Gamma = 1, the search steps lower, and
# should it not at the upper point, higher, as from any pair.


def heave_pair_rel(fidelity, anchor_hz, tolerance_hz):
    """(below, above) of an anchored heave search's first pair relative to its anchor
    ``anchor_hz`` [Hz] (Gamma = 1): (0, ``fidelity.heave_pair_rel``), or with that None
    (0, ``tolerance_hz`` / anchor), the search's final bracket (at most 0.5)."""
    above = fidelity.heave_pair_rel
    if above is None:
        above = min(tolerance_hz / anchor_hz, 0.5)
    return (0.0, above)


def anchor_frequency_hz(axis, amplitude_m):
    """The frequency [Hz] an anchored search starts from: Gamma = 1 (heave take-off) or
    Gamma = tan(SWAY_ANCHOR_ANGLE_DEG) (sway, the pseudo-static slide)."""
    g = 1.0 if axis == "heave" else math.tan(math.radians(SWAY_ANCHOR_ANGLE_DEG))
    return frequency_for_gamma(amplitude_m, g)


@dataclass(frozen=True)
class _TankTask:
    """What a picklable tank run (a task for an executor) needs besides its argument."""
    material: object
    fidelity: object
    axis: str
    amplitude_m: float
    fill_fraction: float
    seed: int


@dataclass(frozen=True)
class _ShakeAt(_TankTask):
    """Picklable response function for the search: one shake run at a frequency (read
    back from ``checkpoints`` when that run finished before)."""
    packing: object = None
    checkpoints: object = None

    def __call__(self, frequency_hz):
        kw = dict(amplitude_m=self.amplitude_m, fill_fraction=self.fill_fraction,
                  seed=self.seed, packing=self.packing)
        if self.checkpoints is None:
            return shake(self.material, self.fidelity, self.axis, frequency_hz, **kw)
        from ..storage import material_key
        key = {"material": material_key(self.material), "fidelity": self.fidelity.todict(),
               "axis": self.axis, "frequency_hz": float(frequency_hz),
               "amplitude_m": self.amplitude_m, "fill_fraction": self.fill_fraction,
               "seed": self.seed}
        return self.checkpoints.run("shake", key, shake, self.material, self.fidelity,
                                    self.axis, frequency_hz, **kw)


def _component(axis):
    return (lambda run: run.response_vertical_d) if axis == "heave" else (
        lambda run: run.response_d)


def critical_frequency_search(material, fidelity, axis, amplitude_m=0.10, fill_fraction=0.5,
                              threshold_d=None, f_min_hz=DEFAULT_F_MIN_HZ,
                              f_max_hz=DEFAULT_F_MAX_HZ, tolerance_hz=None, coarse_hz=None,
                              seed=0, executor=None, points_per_round=1, checkpoints=None,
                              fills=None):
    """Lowest frequency [Hz] whose response (vertical for heave, horizontal for sway)
    exceeds ``threshold_d`` [d]: a coarse sweep in parallel, then bisection (see
    :func:`.frequency_search.critical_frequency`), or, for ``fidelity.search ==
    "anchored"`` and no explicit ``coarse_hz``, from :func:`anchor_frequency_hz`
    (clipped to the range): heave from the pair :func:`heave_pair_rel`, sway from the
    anchor -+ ``fidelity.sway_pair_rel``. ``tolerance_hz`` [Hz], the final bracket's
    width: default ``fidelity.search_tolerance_hz``. ``fills``: a :class:`SharedFills`
    the bed is taken from (an assessment's, shared with its other search), or None: filled
    here. Returns (Search, {f: ShakeRun})."""
    from .frequency_search import critical_frequency
    # the default sweep runs the seed's frequencies first and 2.5 and 3.0 Hz only when
    # nothing crossed below 2 Hz (they cannot move the lowest crossing)
    anchored = fidelity.search == "anchored" and coarse_hz is None   # explicit: a sweep
    default_coarse = (COARSE_HZ if coarse_hz is None and not anchored and (
        f_min_hz, f_max_hz) == (DEFAULT_F_MIN_HZ, DEFAULT_F_MAX_HZ) else None)
    if axis not in DEFAULT_THRESHOLD_D:
        raise ValueError(f"axis = {axis!r}: must be 'sway' or 'heave'")
    thr = DEFAULT_THRESHOLD_D[axis] if threshold_d is None else float(threshold_d)
    # one bed for every frequency, filled with the stiffest contacts the search needs (at
    # f_max), so that the runs differ by their frequency alone
    packing = (fill_tank if fills is None else fills.fill)(
        material, fidelity, fill_fraction, seed,
        shake_stiffness_scale(material, fidelity, amplitude_m, f_max_hz, fill_fraction))
    tol = fidelity.search_tolerance_hz if tolerance_hz is None else tolerance_hz
    anchor = (min(max(anchor_frequency_hz(axis, amplitude_m), f_min_hz), f_max_hz)
              if anchored else None)
    search = critical_frequency(
        _ShakeAt(material, fidelity, axis, float(amplitude_m), float(fill_fraction), int(seed),
                 packing, checkpoints),
        f_min_hz, f_max_hz, thr, executor=executor,
        tolerance_hz=tol,
        anchor_rel=(heave_pair_rel(fidelity, anchor, tol) if axis == "heave" and anchored
                    else fidelity.sway_pair_rel),
        points_per_round=points_per_round, value=_component(axis),
        coarse_hz=default_coarse if coarse_hz is None else coarse_hz,
        coarse_batch=len(SEED_FIGURE_FREQUENCIES_HZ) if default_coarse else None,
        anchor_hz=anchor)
    return search, dict(search.runs)


# --- hysteresis: the same bed driven up and down through a staircase of frequencies ----
HYSTERESIS_MEASURE_CYCLES = 3   # measured: the last cycles of each held step


def staircase_response(material, fidelity, axis, frequencies_hz, amplitude_m=0.10,
                       fill_fraction=0.5, seed=0):
    """Drive one bed through ``frequencies_hz`` in the given order (a :class:`Staircase`,
    continuous phase) and return [(frequency_hz, response_d, response_vertical_d)], each
    over the last HYSTERESIS_MEASURE_CYCLES cycles of its step."""
    from ..scenes.motions import Staircase
    d = material.diameter_m
    box = tank_for(material, fidelity)
    scale = shake_stiffness_scale(material, fidelity, amplitude_m, max(frequencies_hz),
                                  fill_fraction)
    packing = fill_tank(material, fidelity, fill_fraction, seed, scale)
    cc, model = material_contact(material, scale, **fidelity.contact_options())
    motion = Staircase(axis, tuple(float(f) for f in frequencies_hz), amplitude_m)
    sim = _tank_simulation(packing, cc, model, box, motion.kinematics(), fidelity)
    chunk = max(int(round(1.0 / max(frequencies_hz) / SAMPLES_PER_CYCLE / sim.dt)), 1)
    first = sim.observe()
    rows = [(0.0, first[O_COM_X], first[O_COM_Y])]
    sim.run(chunk, _recorder(rows), t_end_s=motion.duration_s + chunk * sim.dt)
    tr = np.array(rows)
    out = []
    for f, start, end in motion.steps():
        begin = end - HYSTERESIS_MEASURE_CYCLES / f
        r = response_amplitude(tr[:, 0], tr[:, 1], tr[:, 2], d, f, start_s=begin,
                               cycles=HYSTERESIS_MEASURE_CYCLES)
        out.append((f, r.response_d, r.response_vertical_d))
    return out


@dataclass(frozen=True)
class _StaircaseTask(_TankTask):
    """Picklable staircase run: one bed through a sequence of frequencies."""

    def __call__(self, frequencies_hz):
        return staircase_response(self.material, self.fidelity, self.axis, frequencies_hz,
                                  self.amplitude_m, self.fill_fraction, self.seed)


def hysteresis(material, fidelity, axis, frequencies_hz, amplitude_m=0.10, fill_fraction=0.5,
               seed=0, executor=None):
    """The staircase up and down (two independent runs on the same filling seed, in
    parallel when an executor is given): {"up": [...], "down": [...]} of
    (frequency_hz, response_d, response_vertical_d), both sorted by frequency."""
    up = tuple(sorted(float(f) for f in frequencies_hz))
    task = _StaircaseTask(material, fidelity, axis, float(amplitude_m), float(fill_fraction),
                          int(seed))
    runs = list(executor.map(task, [up, up[::-1]])) if executor else [task(up), task(up[::-1])]
    return {"up": sorted(runs[0]), "down": sorted(runs[1])}
