"""Cargo shift in a ship's hold: a hold section filled with the cargo, moved by a ship
motion (roll, sway, heave, or a record), and the permanent shift of the cargo afterwards
held against the International Grain Code's assumed shift.

The scene (issue 14): the section of a :class:`~imsbc_tool.holds.Hold` scaled to the model
(:func:`~imsbc_tool.scenes.hold.hold_container`, by default the seed tank's 192 mm breadth)
and lined with wall particles; filled by the tilting box's protocol
(:func:`~imsbc_tool.scenes.packing.fill_section`) to a level (``fill``: a height above the
inner bottom [m, ship], or 'filled': the top less the hold's void depth); then the motion,
played at the Froude scale (lengths x scale, times x sqrt(scale), angles unchanged), about
the container-frame origin, which is the hold's roll axis; then SETTLE_AFTER_S [s, model]
upright at rest. The grains are the cargo's own size, not scaled (a limit the report
states).

Measured (container frame, model scale): the cargo's mass centre over time; the permanent
shift, the mass centre at the end less at the start [m] and its transverse part in mean
diameters; the final free-surface angle [deg] (positive when the surface rises to
starboard, +x); and at ship scale the heeling moment per metre of hold of that shift,
rho_b g A dx / scale [N m/m] (A the cargo's area below the level surface, ship scale, the
area the Code's moment also uses; rho_b the bulk density, see :func:`bulk_density`),
beside the Code's assumed moment of the same section and fill
(:func:`~imsbc_tool.regulation.grain.assumed_heeling_moment`, with its factor) and their
ratio. The simulated moment uses |dx|: the ship heels to whichever side the cargo went.
"""
import math
import os
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from ..analysis import free_surface_angle
from ..constants import STANDARD_GRAVITY
from ..engine import Simulation
from ..engine.config import O_COM_X, O_COM_Y, O_TIME
from ..fidelity import stiffness_scale_for
from ..regulation import constants as RC
from ..regulation import grain
from ..scenes import material_contact
from ..scenes.hold import hold_container
from ..scenes.packing import PACKING_FRACTION_3D, fill_section

SETTLE_AFTER_S = 0.5          # at rest, upright, after the motion [s, model]
SAMPLES_PER_S = 100           # mass-centre samples per second of model time
DOMAIN_MARGIN_D = 4.0
MIN_LEVEL_D = 4.0             # a bed shallower than this many mean diameters is refused
# The overlap guard / d while the hold moves: a roll well past the angle of repose slides
# the bed down the hopper and against the side, a landing like the shaking tank's.
SHIFT_OVERLAP_GUARD = 0.10
SURFACE_EVERY_S = 0.05        # the free surface's angle is fitted this often [s, model]


def fill_level_m(hold, fill):
    """(kind, level [m above the inner bottom, ship]) of ``fill``: 'filled' (the section's
    top less the hold's void depth) or a fill height H [m] (0 < H < the section's top).
    ValueError naming the value and the range otherwise."""
    top = hold.top_m
    if isinstance(fill, str):
        if fill != RC.GRAIN_FILL_FILLED:
            raise ValueError(f"--fill {fill!r}: must be 'filled' or a fill height in metres "
                             f"above the inner bottom, 0 < H < {top:g}")
        return RC.GRAIN_FILL_FILLED, top - hold.filled_void_m
    if isinstance(fill, bool) or not isinstance(fill, (int, float)) or not math.isfinite(fill) \
            or not 0 < fill < top:
        raise ValueError(f"--fill {fill!r}: a fill height must be a number of metres with "
                         f"0 < H < {top:g} (the top of the hold's section), or 'filled'")
    return RC.GRAIN_FILL_PARTLY, float(fill)


def bulk_density(material):
    """(rho_b [kg/m^3], basis): the declared bulk density, else 1000 / the declared stowage
    factor, else the solid density x the random close packing of spheres (0.64)."""
    cargo = material.cargo
    if cargo is not None and cargo.bulk_density_kg_per_m3:
        return float(cargo.bulk_density_kg_per_m3), "declared bulk density"
    if cargo is not None and cargo.stowage_factor_m3_per_t:
        return (1000.0 / cargo.stowage_factor_m3_per_t,
                f"1000 / the declared stowage factor ({cargo.stowage_factor_m3_per_t:g} m3/t)")
    return (material.density_kg_per_m3 * PACKING_FRACTION_3D,
            f"solid density x {PACKING_FRACTION_3D:g} (random close packing of spheres; no "
            "bulk density or stowage factor declared)")


@dataclass(frozen=True)
class Section:
    """A filled-section scene's fixed parts: the container (model scale), the fill kind
    and level (ship [m above the inner bottom] and frame [m]), the contacts."""
    container: object
    fill: str
    level_ship_m: float
    level_frame_m: float
    cc: object
    model: object


def prepared_section(material, fidelity, hold, fill, scale=None):
    """The :class:`Section` of ``hold`` filled with ``material`` to ``fill`` at ``scale``
    (model / ship; default the seed tank's breadth), its contacts softened as far as the
    bed's depth allows (the tilting box's rule)."""
    d = material.diameter_m
    container = hold_container(hold, d, scale=scale)
    kind, level = fill_level_m(hold, fill)
    level_frame = float(container.section_to_frame(np.array([[0.0, level]]))[0, 1])
    floor = float(container.polygon_m[:, 1].min())
    if level_frame - floor < MIN_LEVEL_D * d:
        raise ValueError(
            f"the fill level is {(level_frame - floor) / d:.3g} mean diameters above the floor "
            f"at scale {container.scale:.4g}: at least {MIN_LEVEL_D:g} are needed for a bulk "
            "cargo; fill higher or use a larger model scale (shift --scale)")
    cc, model = material_contact(material, stiffness_scale_for(
        material, fidelity.overlap_bound, level_frame - floor), **fidelity.contact_options())
    return Section(container=container, fill=kind, level_ship_m=level,
                   level_frame_m=level_frame, cc=cc, model=model)


def fill_hold(material, fidelity, section, seed):
    """The section filled to its level (a :class:`~imsbc_tool.scenes.packing.Packing`)."""
    return fill_section(section.container, section.level_frame_m, material.sizes,
                        section.cc.density_kg_per_m3, section.model,
                        np.random.default_rng(seed), **fidelity.engine_options())


@dataclass(frozen=True)
class ShiftRun:
    """One filling moved once: mass centre at the start and end [m, model, frame], the
    permanent shift [m] (transverse, vertical) and in mean diameters (transverse), the
    final surface angle [deg] (None when it cannot be fitted), the largest roll each way
    [deg], the trace (time_s, roll_deg, com_x_m, com_y_m), snapshots, and the surface
    angle in the hold's frame every SURFACE_EVERY_S where it can be fitted (time_s,
    roll_deg, surface_angle_deg)."""
    seed: int
    particles: int
    com_start_m: tuple
    com_end_m: tuple
    permanent_shift_m: tuple
    permanent_shift_d: float
    final_surface_angle_deg: float | None
    roll_range_deg: tuple
    runtime_s: float
    trace: dict = field(repr=False, default_factory=dict)
    snapshots: dict = field(repr=False, default_factory=dict)
    surface: dict = field(repr=False, default_factory=dict)

    def summary(self):
        out = asdict(self)
        for key in ("trace", "snapshots", "surface"):
            out.pop(key)
        return out


def _view(sim, roll_deg):
    """The particles now (frame positions, radii, speed relative to the hold), with the
    roll angle [deg] and the time [s, model]."""
    a = sim.active_mask
    speed = np.hypot(sim.vel[a, 0], sim.vel[a, 1])
    return {"positions_m": sim.pos[a].astype(np.float32), "radii_m": sim.rad[a].astype(np.float32),
            "speed_m_per_s": speed.astype(np.float32), "roll_deg": np.float32(roll_deg),
            "time_s": np.float32(sim.t)}


def _surface_angle(section, pos, rad):
    """The free-surface angle [deg] of the bed in the frame, fitted over the section's
    breadth at the level (ValueError -> None: too few surface bins)."""
    poly = section.container.polygon_m
    below = grain.clip_below_line(poly, 0.0, section.level_frame_m)
    x_lo, x_hi = float(below[:, 0].min()), float(below[:, 0].max())
    try:
        return free_surface_angle(pos, rad, x_hi - x_lo, x_left_m=x_lo)
    except ValueError:
        return None


class _Record:
    """What a moving section's run records: rows (time [s, model], roll [deg], mass centre
    x, y [m, frame], and any extra columns), snapshots at the start, at the largest roll
    each way (starboard down: a negative angle, the frame turned clockwise; port down) and
    at the end; and the :class:`ShiftRun` they make."""

    def __init__(self, sim, section, extra=()):
        first = sim.observe()
        self.section, self.extra = section, tuple(extra)
        self.rows = [(0.0, 0.0, first[O_COM_X], first[O_COM_Y]) + (0.0,) * len(self.extra)]
        self.snaps = {"start": _view(sim, 0.0)}
        self.extreme = {"port": 0.0, "starboard": 0.0}
        self.surface = []                  # (time [s], roll [deg], surface angle [deg])
        self._next_surface_s = 0.0
        self._surface(sim, 0.0)

    def _surface(self, sim, angle_deg):
        """Every SURFACE_EVERY_S: the free surface's angle in the hold's frame, where it
        can be fitted."""
        if sim.t + 1e-12 < self._next_surface_s:
            return
        self._next_surface_s = sim.t + SURFACE_EVERY_S
        a = sim.active_mask
        alpha = _surface_angle(self.section, sim.pos[a], sim.rad[a])
        if alpha is not None:
            self.surface.append((sim.t, angle_deg, alpha))

    def add(self, sim, obs, angle_deg, *extra):
        self.rows.append((obs[O_TIME], angle_deg, obs[O_COM_X], obs[O_COM_Y]) + extra)
        side = "starboard" if angle_deg < 0 else "port"
        if abs(angle_deg) > abs(self.extreme[side]):
            self.extreme[side] = angle_deg
            self.snaps[side] = _view(sim, angle_deg)
        self._surface(sim, angle_deg)

    def run(self, sim, angle_deg, seed, d, section, t0):
        """The :class:`ShiftRun` at the end (the section now at ``angle_deg``)."""
        self.snaps["end"] = _view(sim, angle_deg)
        tr = np.array(self.rows)
        start, end = tr[0, 2:4], tr[-1, 2:4]
        shift = end - start
        a = sim.active_mask
        trace = {"time_s": tr[:, 0], "roll_deg": tr[:, 1], "com_x_m": tr[:, 2],
                 "com_y_m": tr[:, 3]}
        trace.update({name: tr[:, 4 + k] for k, name in enumerate(self.extra)})
        surf = np.array(self.surface).reshape(-1, 3)
        return ShiftRun(seed=int(seed), particles=int(a.sum()),
                        com_start_m=tuple(map(float, start)), com_end_m=tuple(map(float, end)),
                        permanent_shift_m=tuple(map(float, shift)),
                        permanent_shift_d=float(shift[0] / d),
                        final_surface_angle_deg=_surface_angle(section, sim.pos[a], sim.rad[a]),
                        roll_range_deg=(float(tr[:, 1].min()), float(tr[:, 1].max())),
                        runtime_s=time.perf_counter() - t0, trace=trace, snapshots=self.snaps,
                        surface={"time_s": surf[:, 0], "roll_deg": surf[:, 1],
                                 "surface_angle_deg": surf[:, 2]})


def run_shift(material, fidelity, section, kinematics, seed, packing=None):
    """Fill (unless ``packing`` is given), move the section by ``kinematics`` (an engine
    :class:`~imsbc_tool.engine.Kinematics` at model scale, the roll axis at the frame's
    origin), then SETTLE_AFTER_S at rest; a :class:`ShiftRun`."""
    t0 = time.perf_counter()
    d = material.diameter_m
    if packing is None:
        packing = fill_hold(material, fidelity, section, seed)
    cc, model = section.cc, section.model
    container = section.container
    table = kinematics.table
    duration = float(table[-1, 0]) + SETTLE_AFTER_S
    sim = Simulation(packing.positions_m, packing.radii_m, cc.density_kg_per_m3, model,
                     container.walls(), domain_m=container.domain(DOMAIN_MARGIN_D * d),
                     kinematics=kinematics, escape="error",
                     **{**fidelity.engine_options(),
                        "overlap_max": max(fidelity.overlap_guard, SHIFT_OVERLAP_GUARD)})
    record = _Record(sim, section)

    def roll_deg(t):
        return float(np.degrees(np.interp(t, table[:, 0], table[:, 1])))

    chunk = max(int(round(1.0 / SAMPLES_PER_S / sim.dt)), 1)
    sim.run(chunk, lambda sim, obs: record.add(sim, obs, roll_deg(obs[O_TIME])),
            t_end_s=duration)
    return record.run(sim, roll_deg(sim.t), seed, d, section, t0)


def _code_moment(material, hold, section):
    """What every simulated moment of this section is held against, computed once: the
    bulk density (rho_b [kg/m^3] and its basis), the cargo area below the level [m^2, ship],
    and the Code's assumed moment of the same section and fill (results' ``grain_code``
    entry without the ratio)."""
    rho, basis = bulk_density(material)
    fill = RC.GRAIN_FILL_FILLED if section.fill == RC.GRAIN_FILL_FILLED \
        else section.level_ship_m
    assumed = grain.assumed_heeling_moment(hold.section_polygon(), fill,
                                           void_depth_m=hold.filled_void_m)
    code = grain.heeling_moment_n_m_per_m(assumed.vhm_m4_per_m, bulk_density_kg_per_m3=rho)
    return {"bulk_density_kg_per_m3": rho, "bulk_density_basis": basis,
            "cargo_area_m2": assumed.surface.area_m2,
            "grain_code": {"assumed_shift_deg": assumed.assumed_shift_deg,
                           "fill": assumed.fill, "factor": assumed.factor,
                           "factor_basis": assumed.factor_basis,
                           "transverse_moment_m4_per_m": assumed.transverse_moment_m4_per_m,
                           "vhm_m4_per_m": assumed.vhm_m4_per_m,
                           "heeling_moment_n_m_per_m": code}}


def heeling_moments(material, hold, section, shift_x_m, code=None):
    """The simulated heeling moment of a transverse shift ``shift_x_m`` [m, model] beside
    the Code's assumed one for the same section and fill (ship scale, per metre of hold),
    as the results' ``heeling_moment_n_m_per_m`` and ``grain_code`` entries; ``code``:
    :func:`_code_moment` of this section when already computed."""
    code = _code_moment(material, hold, section) if code is None else code
    moment = (code["bulk_density_kg_per_m3"] * STANDARD_GRAVITY * code["cargo_area_m2"]
              * abs(shift_x_m) / section.container.scale)
    assumed = code["grain_code"]["heeling_moment_n_m_per_m"]
    return {**code, "heeling_moment_n_m_per_m": moment,
            "grain_code": {**code["grain_code"],
                           "ratio": moment / assumed if assumed > 0 else None}}


# --- fillings, statistics, the search -------------------------------------------------------
SHIFT_SCHEMA = 1
DEFAULT_FILLINGS = 3
SEARCH_THRESHOLD_D = 1.0          # a permanent shift of one mean diameter counts as a shift
SEARCH_RANGE_DEG = (2.0, 60.0)    # roll amplitudes searched [deg]
SEARCH_TOLERANCE_DEG = 1.0        # the final bracket's width [deg]
SEARCH_COARSE_POINTS = 6


def _shift_task(checkpoints, key, material, fidelity, section, motion, seed):
    """One filling: fill the section and move it (a worker-process task); kept in (and,
    resuming, read back from) ``checkpoints`` under ``key`` when given."""
    def run():
        return run_shift(material, fidelity, section,
                         motion.hold_kinematics(section.container), seed)
    return run() if checkpoints is None else checkpoints.run("shift", {**key, "seed": seed}, run)


def _coupled_task(checkpoints, key, material, fidelity, section, coupled, seed):
    """One filling rolled with the ship: ``coupled`` = (ship, waves, cargo mass [kg])."""
    ship, waves, cargo_kg = coupled

    def run():
        return run_coupled(material, fidelity, section, ship, waves, seed, cargo_kg)
    return run() if checkpoints is None else checkpoints.run("coupled", {**key, "seed": seed},
                                                             run)


def _task_key(material, hold, fill, fidelity, motion, ship, waves, scale):
    """What a filling's result depends on, for its checkpoint (the code's own hash is
    added by :class:`~imsbc_tool.storage.Checkpoints`)."""
    from ..storage import material_key
    return {"material": material_key(material), "hold": hold.sha256 or hold.todict(),
            "fill": fill, "fidelity": fidelity.todict(), "scale": scale,
            "motion": motion.todict() if motion is not None else None,
            "ship": None if ship is None else (ship.sha256 or ship.todict()),
            "waves": None if waves is None else [waves.height_m, waves.period_s,
                                                  waves.cycles, waves.phase_rad]}


def mean_ci95(values):
    """(mean, [lo, hi] or None, standard deviation or None) of ``values``: the 95 %
    interval of the mean, Student's t at n - 1 degrees of freedom (None for n < 2)."""
    from scipy import stats
    x = np.asarray(values, float)
    mean = float(x.mean())
    if x.size < 2:
        return mean, None, None
    sd = float(x.std(ddof=1))
    half = float(stats.t.ppf(RC.CI_T_QUANTILE, x.size - 1)) * sd / math.sqrt(x.size)
    return mean, [mean - half, mean + half], sd


def _stat(values):
    mean, ci, sd = mean_ci95(values)
    return {"mean": mean, "ci95": ci, "std": sd, "values": [float(v) for v in values]}


def summarise(material, hold, section, runs):
    """results.json's ``shift`` section from the fillings' :class:`ShiftRun` s."""
    d = material.diameter_m
    dx = [r.permanent_shift_m[0] for r in runs]
    dy = [r.permanent_shift_m[1] for r in runs]
    code_moment = _code_moment(material, hold, section)
    per = [heeling_moments(material, hold, section, x, code_moment) for x in dx]
    code = per[0]["grain_code"]
    moment = _stat([p["heeling_moment_n_m_per_m"] for p in per])
    ratio = _stat([p["grain_code"]["ratio"] or 0.0 for p in per])
    angles = [r.final_surface_angle_deg for r in runs if r.final_surface_angle_deg is not None]
    return {
        "fill": section.fill, "fill_height_m": section.level_ship_m,
        "scale": section.container.scale, "fillings": len(runs),
        "particles": [r.particles for r in runs],
        "permanent_shift_m": [float(np.mean(dx)), float(np.mean(dy))],
        "permanent_shift_x_m": _stat(dx), "permanent_shift_y_m": _stat(dy),
        "permanent_shift_d": float(np.mean(dx)) / d,
        "permanent_shift_d_stats": _stat([x / d for x in dx]),
        "final_surface_angle_deg": float(np.mean(angles)) if angles else None,
        "final_surface_angle_stats": _stat(angles) if angles else None,
        "heeling_moment_n_m_per_m": moment["mean"], "heeling_moment_stats": moment,
        "bulk_density_kg_per_m3": per[0]["bulk_density_kg_per_m3"],
        "bulk_density_basis": per[0]["bulk_density_basis"],
        "cargo_area_m2": per[0]["cargo_area_m2"],
        "grain_code": {**code, "ratio": ratio["mean"], "ratio_stats": ratio},
        "runs": [r.summary() for r in runs],
    }


class _ShiftAt:
    """The permanent shift at one roll amplitude [deg], from one filled bed (picklable)."""

    def __init__(self, material, fidelity, section, packing, motion):
        self.material, self.fidelity, self.section = material, fidelity, section
        self.packing, self.motion = packing, motion

    def __call__(self, amplitude_deg):
        from dataclasses import replace
        motion = replace(self.motion, amplitude_deg=float(amplitude_deg))
        return run_shift(self.material, self.fidelity, self.section,
                         motion.hold_kinematics(self.section.container), 0,
                         packing=self.packing)


def _shift_d(run):
    return abs(run.permanent_shift_d)


def roll_amplitude_search(material, fidelity, section, motion, seed, executor=None,
                          threshold_d=SEARCH_THRESHOLD_D, range_deg=SEARCH_RANGE_DEG,
                          tolerance_deg=SEARCH_TOLERANCE_DEG):
    """The smallest roll amplitude [deg] whose permanent shift exceeds ``threshold_d`` mean
    diameters, at the motion's period, on one filled bed (``seed``): the frequency
    search's sweep and bisection over the amplitude. ``motion`` is a
    :class:`~imsbc_tool.scenes.motions.Roll` (its amplitude is replaced)."""
    from .frequency_search import critical_frequency
    packing = fill_hold(material, fidelity, section, seed)
    s = critical_frequency(_ShiftAt(material, fidelity, section, packing, motion),
                           range_deg[0], range_deg[1], threshold_d,
                           coarse_points=SEARCH_COARSE_POINTS, tolerance_hz=tolerance_deg,
                           executor=executor, value=_shift_d)
    lo, hi = s.bracket_hz
    if s.status == "found":
        message = (f"smallest roll amplitude with a permanent shift over {threshold_d:g} d: "
                   f"{s.critical_frequency_hz:.1f} deg (bracket {lo:.1f} to {hi:.1f} deg)")
    elif s.status == "above_at_min":
        message = f"the cargo shifts over {threshold_d:g} d already at {range_deg[0]:g} deg"
    else:
        message = f"no roll amplitude up to {range_deg[1]:g} deg shifts the cargo {threshold_d:g} d"
    return {"critical_roll_amplitude_deg": s.critical_frequency_hz, "status": s.status,
            "bracket_deg": [lo, hi], "threshold_d": threshold_d,
            "tolerance_deg": tolerance_deg, "message": message,
            "sweep": [[a, r] for a, r in s.sweep], "evaluations": s.evaluations}


def ship_stability(ship, hold, section, shift_results):
    """The Grain Code's intact stability check of ``ship`` (:class:`imsbc_tool.ships.Ship`)
    for the simulated moment beside the Code's assumed one, both taken in all the ship's
    holds alike (hold_count x hold_length_m of this section) at the ship's stowage factor:
    results.json's ``shift.stability`` and the two GrainStability objects (for the figure)."""
    from ..ships import assumed_stability
    fill = RC.GRAIN_FILL_FILLED if section.fill == RC.GRAIN_FILL_FILLED \
        else section.level_ship_m
    assumed = assumed_stability(ship, hold, fill)
    rho_ship = 1000.0 / ship.stowage_factor_m3_per_t
    per_m = (shift_results["heeling_moment_n_m_per_m"] * rho_ship
             / shift_results["bulk_density_kg_per_m3"])
    total = per_m * ship.hold_length_m * ship.hold_count
    simulated = ship.grain_stability(total, source="simulated")
    return ({"ship_name": ship.name, "ship_file": ship.path, "assumption": assumed.assumption,
             "simulated_moment_n_m": total, "assumed_moment_n_m": assumed.heeling_moment_n_m,
             "assumed": assumed.result.todict(), "simulated": simulated.todict(),
             "ship_estimates": list(ship.estimates)},
            [assumed.result, simulated])


def shift_study(material, hold, motion, fill=RC.GRAIN_FILL_FILLED, fidelity="standard",
                fillings=DEFAULT_FILLINGS, seed=0, jobs=None, executor=None, search=None,
                scale=None, progress=None, ship=None, waves=None, checkpoints=None,
                threshold_d=SEARCH_THRESHOLD_D):
    """The cargo-shift assessment: ``fillings`` independent fillings of ``hold`` (a
    :class:`~imsbc_tool.holds.Hold`) with ``material`` to ``fill``, each moved by
    ``motion`` (a ship motion of :mod:`imsbc_tool.scenes.motions`, ship scale), seeds
    seed, seed + 1, ...; with ``search='roll-amplitude'`` (a Roll motion) also the
    smallest amplitude that shifts the cargo over ``threshold_d`` mean diameters; with
    ``waves``
    (:class:`~imsbc_tool.ship_roll.BeamWaves`, needs ``ship``) the motion is the ship's own
    roll in those waves, integrated with the cargo (:func:`run_coupled`; ``motion`` is then
    not used). ``checkpoints``: a :class:`~imsbc_tool.storage.Checkpoints` keeping every
    finished filling (and, resuming, reading them back). Returns (results
    dict, traces {name: columns}, snapshots {name: arrays}, stability: the ship check's
    GrainStability objects, or None without ``ship``)."""
    from concurrent.futures import as_completed

    from ..fidelity import Fidelity, get_preset
    from .assessment import provenance
    from .executors import process_pool, stop_workers, worker_processes
    from .. import __version__
    t0 = time.perf_counter()
    fid = fidelity if isinstance(fidelity, Fidelity) else get_preset(fidelity)
    if fid.dimension != 2:
        raise ValueError("the hold's cargo shift runs in 2D only (a section)")
    if isinstance(fillings, bool) or not isinstance(fillings, int) or fillings < 1:
        raise ValueError(f"fillings = {fillings!r}: must be a whole number >= 1")
    if search not in (None, "roll-amplitude"):
        raise ValueError(f"search = {search!r}: must be 'roll-amplitude' or None")
    if search and not hasattr(motion, "amplitude_deg"):
        raise ValueError("--search roll-amplitude needs a roll (--roll-deg A --roll-period-s "
                         "T), not a sum or a recorded motion")
    if waves is not None and (ship is None or search):
        raise ValueError("--coupled needs --ship SHIP.yaml (the ship that rolls) and no "
                         "--search")
    section = prepared_section(material, fid, hold, fill, scale)
    coupled = None
    if waves is not None:
        area = _code_moment(material, hold, section)["cargo_area_m2"]
        coupled = (ship, waves, cargo_mass_kg(ship, {"cargo_area_m2": area}))
    key = _task_key(material, hold, fill, fid, None if coupled else motion, ship, waves, scale)
    own = executor is None
    pool = process_pool(jobs or os.cpu_count() or 1) if own else executor
    processes = worker_processes(pool) if own else []
    try:
        task, what = (_coupled_task, coupled) if coupled else (_shift_task, motion)
        futures = {pool.submit(task, checkpoints, key, material, fid, section, what, seed + k): k
                   for k in range(fillings)}
        runs = [None] * fillings
        for done, fut in enumerate(as_completed(futures), 1):
            runs[futures[fut]] = fut.result()
            if progress:
                progress(done, fillings)
        searched = (roll_amplitude_search(material, fid, section, motion, seed, executor=pool,
                                          threshold_d=threshold_d)
                    if search else None)
    except BaseException:
        # an interrupt or a failed filling: end the workers still running (what finished
        # is in the checkpoints) instead of waiting for them
        if own:
            pool.shutdown(wait=False, cancel_futures=True)
            stop_workers(processes)
        raise
    if own:
        pool.shutdown(wait=True)
    rolls = None
    if coupled:
        runs, rolls = [r for r, _ in runs], [roll for _, roll in runs]
    section_results = summarise(material, hold, section, runs)
    if rolls:
        section_results["coupled"] = coupled_section(waves, coupled[2], rolls)
    if searched:
        section_results["critical_roll_amplitude_deg"] = searched["critical_roll_amplitude_deg"]
        section_results["search"] = searched
    checks = None
    if ship is not None:
        section_results["stability"], checks = ship_stability(ship, hold, section,
                                                               section_results)
    results = {
        "schema": SHIFT_SCHEMA, "kind": "shift", "tool_version": __version__,
        "seed": int(seed), "provenance": provenance(),
        "material": {"name": material.name, "file": material.path, "sha256": material.sha256,
                     "diameter_mm": material.diameter_m * 1e3,
                     "diameter_rel_std": material.diameter_rel_std,
                     "friction": material.friction, "rolling_friction": material.rolling_friction,
                     "code": material.cargo.code if material.cargo else "imsbc"},
        "hold": {**hold.todict(), "section_polygon_m": hold.section_polygon().tolist()},
        "motion": (motion.todict() if not coupled else
                   {"kind": "coupled", "wave_height_m": waves.height_m,
                    "wave_period_s": waves.period_s, "wave_cycles": waves.cycles,
                    "wave_slope_amplitude_deg": math.degrees(waves.slope_amplitude_rad),
                    "duration_s": waves.duration_s + CALM_PERIODS_AFTER * ship.roll_period_s}),
        "fidelity": fid.todict(),
        "shift": section_results, "runtime_s": time.perf_counter() - t0,
    }
    traces = {f"shift_filling_{r.seed}": r.trace for r in runs}
    traces.update({f"shift_surface_{r.seed}": r.surface for r in runs if r.surface})
    snapshots = {f"shift_{r.seed}_{name}": view for r in runs
                 for name, view in r.snapshots.items()}
    return results, traces, snapshots, checks


# --- the ship's roll coupled with the cargo (the 2016 paper's setting) ----------------------
CALM_PERIODS_AFTER = 2.0      # natural roll periods of calm after the waves [-]


def cargo_mass_kg(ship, section_results):
    """The cargo's mass [kg] in all the ship's holds alike: the section's cargo area [m^2,
    ship] x hold_length_m x hold_count x the ship's stowage density (1000 / SF)."""
    return (section_results["cargo_area_m2"] * ship.hold_length_m * ship.hold_count
            * 1000.0 / ship.stowage_factor_m3_per_t)


def run_coupled(material, fidelity, section, ship, waves, seed, cargo_kg, packing=None):
    """The ship's one-degree-of-freedom roll in ``waves`` (:class:`~imsbc_tool.ship_roll.
    BeamWaves`, ship scale) integrated together with the cargo: the ship's roll over each
    chunk (a 40th of the wave period) is the section's container motion for that chunk,
    played at the Froude scale, and the cargo's heeling arm at the chunk's end (its mass
    centre's shift at ship scale, ``cargo_kg`` [kg] of it in the ship, the same in every
    hold) is fed back into the next; then CALM_PERIODS_AFTER natural periods of calm. A
    (:class:`ShiftRun`, :class:`~imsbc_tool.ship_roll.RollSummary`) pair."""
    from ..engine import Kinematics
    from ..ship_roll import ShipRoll, cargo_heeling_arm_m, summarize
    t0 = time.perf_counter()
    d = material.diameter_m
    if packing is None:
        packing = fill_hold(material, fidelity, section, seed)
    container = section.container
    root = math.sqrt(container.scale)
    model = ShipRoll(ship, waves)
    n_chunks = int(math.ceil((waves.duration_s + CALM_PERIODS_AFTER * ship.roll_period_s)
                             / model.chunk_s))

    def model_table(chunk):
        """A chunk's table (ship times) at the model's scale, with no pivot acceleration."""
        t, th, thd, thdd = chunk.table.T
        zero = np.zeros_like(t)
        return Kinematics(np.column_stack([t * root, th, thd / root, thdd / root ** 2,
                                           zero, zero]))

    state = model.start()
    chunk = model.step(state, 0.0)
    cc = section.cc
    sim = Simulation(packing.positions_m, packing.radii_m, cc.density_kg_per_m3, section.model,
                     container.walls(), domain_m=container.domain(DOMAIN_MARGIN_D * d),
                     kinematics=model_table(chunk), escape="error",
                     **{**fidelity.engine_options(),
                        "overlap_max": max(fidelity.overlap_guard, SHIFT_OVERLAP_GUARD)})
    record = _Record(sim, section, extra=("cargo_arm_m",))
    start = np.array(record.rows[0][2:4])
    chunks = []
    arm = 0.0
    for k in range(n_chunks):
        if k:
            chunk = model.step(state, arm)
            sim.set_kinematics(model_table(chunk))
        chunks.append(chunk)
        state = chunk.state
        t_end = state.t_s * root
        sim.advance(max(int(round((t_end - sim.t) / sim.dt)), 1))
        obs = sim.observe()
        shift_m = (np.array([obs[O_COM_X], obs[O_COM_Y]]) - start) / container.scale
        arm = cargo_heeling_arm_m(shift_m[0], shift_m[1], state.roll_rad, cargo_kg,
                                  ship.displacement_kg)
        record.add(sim, obs, math.degrees(state.roll_rad), arm)
    summary = summarize(model, chunks, final_cargo_arm_m=arm)
    return record.run(sim, math.degrees(state.roll_rad), seed, d, section, t0), summary


def coupled_section(waves, cargo_kg, rolls):
    """results.json's ``shift.coupled``: the waves, the cargo's mass, each filling's roll
    summary and the means (with 95 % intervals) of the largest roll, the list after the
    waves and the list at which GZ balances the cargo's final arm."""
    from ..ship_roll import CHUNKS_PER_WAVE_PERIOD
    out = {"wave_height_m": waves.height_m, "wave_period_s": waves.period_s,
           "wave_cycles": waves.cycles,
           "wave_slope_amplitude_deg": math.degrees(waves.slope_amplitude_rad),
           "cargo_mass_kg": cargo_kg, "chunks_per_wave_period": CHUNKS_PER_WAVE_PERIOD,
           "fillings": [r.todict() for r in rolls]}
    for key in ("max_roll_deg", "list_after_waves_deg", "balance_list_deg"):
        values = [getattr(r, key) for r in rolls if getattr(r, key) is not None]
        out[key] = _stat(values) if values else None
    return out
