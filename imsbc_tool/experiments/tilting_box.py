"""The virtual IMSBC tilting-box test (IMSBC Code App. 2, 2.1).

Each filling: a box of wall particles (rough floor and end walls, open top) of the
regulatory 3:1 cross-section at the preset's scale, filled by the Code's procedure
(:func:`scenes.packing.fill_box`), then tilted about its lower bottom edge (the pivot at
the box-frame origin; counter-clockwise, so the material slides towards -x) at the given
rate, optionally approached faster up to a fraction of the expected onset. The box-frame
mass centre is recorded; the onset of bulk sliding is detected from its downslope jump
(:func:`analysis.detect_slide_onset`), and the free-surface angle is measured at the end.
Fillings are independent tasks for a ``concurrent.futures`` executor.

With ``fidelity.dimension == 3`` the box is a slab of spheres (:class:`scenes.box.Slab`):
the same cross-section, periodic along a depth of ``fidelity.depth_d`` mean diameters,
tilted about the same edge (the depth axis z); the onset is detected from the same
mass centre (x, y), the trace also records its z, and the snapshots are the front view.
With ``fidelity.side_walls`` the depth is closed by front and back walls instead
(:class:`scenes.box.WalledBox`, the Code's box: 400/600 of the length deep unless
``fidelity.depth_d`` says otherwise), filled, tilted and detected in the same way.
"""
import math
import os
import time
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field

import numpy as np

from ..analysis import OnsetCriteria, detect_slide_onset, downslope_motion, free_surface_angle
from ..analysis.stopping import CI_DEG, MAX_FILLINGS, decide
from ..engine import EngineError, Simulation
from ..engine.config import (DEFAULT_SKIN_OVER_D, O_ACTIVE, O_COM_X, O_COM_Y, O_COM_Z,
                             O_TIME)
from ..fidelity import stiffness_scale_for
from ..regulation.constants import TILT_RATE_DEG_PER_S
from ..scenes import material_contact
from ..scenes.box import Box
from ..scenes.motions import Tilt
from ..scenes.packing import fill_box
from .executors import LOST, process_pool

MAX_ANGLE_DEG = 60.0          # the tilt stops here if nothing slid (Code: >= 50 deg range)
POST_ONSET_DEG = 1.0          # keep tilting this far past the onset of the slide confirmed in
                              # bulk, then measure the surface
SAMPLE_DEG = 0.02             # record the mass centre every this many degrees of tilt ...
SAMPLE_MAX_S = 0.05           # ... and at least this often [s]
CHECK_EVERY_DEG = 0.25        # run the onset detector on the trace this often
DOMAIN_MARGIN_D = 4.0         # simulated region around the box, in diameters
PRETILT_MARGIN_DEG = 1.0      # an onset this close to the end of the fast approach repeats
                              # the filling at the test rate throughout
PARTIAL_EVERY_S = 60.0        # a filling's state is checkpointed this often [s of computing]
DOWNSLOPE = -1                # the box tilts counter-clockwise: the cargo slides towards -x


@dataclass(frozen=True)
class Filling:
    """One filling's result. Angles [deg]. ``onset_angle_deg``: the start of the slide
    that moved the mass centre at least OnsetCriteria.bulk_d (1 d) downslope when
    ``confirmed``, else the first slip's; ``first_slip_angle_deg``: the first slip past the
    detector's displacement and speed criteria; ``precursors``: ((angle_deg, size_d), ...)
    of the slips before the bulk slide. ``trace`` (time_s, angle_deg, com_x_m, com_y_m,
    particles, downslope_d) per sample, for figures and CSV (not part of the JSON summary)."""
    seed: int
    particles: int
    onset_angle_deg: float | None
    residual_angle_deg: float | None
    removed_particles: int
    runtime_s: float
    message: str
    sensitivity: tuple
    dt_s: float
    pretilt_repeated: bool
    confirmed: bool = False
    first_slip_angle_deg: float | None = None
    precursors: tuple = ()
    trace: dict = field(repr=False, default_factory=dict)
    snapshots: dict = field(repr=False, default_factory=dict)
    frames: list = field(repr=False, default_factory=list)

    def summary(self):
        d = {k: v for k, v in self.__dict__.items()
             if k not in ("trace", "snapshots", "frames")}
        d["sensitivity"] = [list(p) for p in self.sensitivity]
        d["precursors"] = [list(p) for p in self.precursors]
        return d


# The faster approach is used only for contact laws whose onset was measured to be nearly
# rate-independent: Cundall-Strack acetate at standard gave 20.3, 21.8 and 21.3 deg at
# 17.2, 1.2 and 0.3 deg/s. Haff-Werner contacts creep (and in the semi-implicit form at a
# tilting-box step creep far faster than gamma_s says), so their onset depends on the rate
# (13.1, 17.6, 19.4 deg) and a fast approach moved one filling's onset from 21.6 to 14.6
# deg: they are tilted at the test rate throughout.
PRETILT_TANGENTIAL = ("cundall_strack",)


def _uses_pretilt(material, fidelity, rate_deg_per_s):
    return (material.tangential in PRETILT_TANGENTIAL
            and fidelity.pretilt_rate_deg_per_s > rate_deg_per_s
            and fidelity.pretilt_until_deg > 0)


def _tilt_for(rate_deg_per_s, fidelity, pretilt=True):
    if pretilt:
        return Tilt(rate_deg_per_s=rate_deg_per_s, max_angle_deg=MAX_ANGLE_DEG,
                    pretilt_rate_deg_per_s=fidelity.pretilt_rate_deg_per_s,
                    pretilt_until_deg=fidelity.pretilt_until_deg)
    return Tilt(rate_deg_per_s=rate_deg_per_s, max_angle_deg=MAX_ANGLE_DEG)


@dataclass(frozen=True)
class Frame:
    """The particles at one instant of a tilt, in the box frame: positions [m], velocities
    relative to the box [m/s], total forces [N] (float32 to keep the transfer small) and the
    active mask; ``time_s`` and ``angle_deg`` of the instant."""
    time_s: float
    angle_deg: float
    positions_m: np.ndarray
    velocities_m_per_s: np.ndarray
    forces_n: np.ndarray | None
    active: np.ndarray


def _frame(sim, angle_deg, with_forces):
    return Frame(time_s=float(sim.t), angle_deg=float(angle_deg),
                 positions_m=sim.pos.astype(np.float32),
                 velocities_m_per_s=sim.vel.astype(np.float32),
                 forces_n=sim.force.astype(np.float32) if with_forces else None,
                 active=sim.active_mask.copy())


def _speed(velocities):
    """Speeds (n,) of velocities (n, nd): hypot in 2D (as before 3D existed), the norm in 3D."""
    if velocities.shape[1] == 2:
        return np.hypot(*velocities.T)
    return np.linalg.norm(velocities, axis=1)


def _front_view(positions, radii):
    """The front view (x, y) of 3D positions (m, 3) and their radii; the (unique) points of
    2D ones unchanged."""
    if positions.shape[1] == 2:
        return positions, radii
    view, first = np.unique(positions[:, :2], axis=0, return_index=True)
    return view, radii[first]


def _cut(positions, radii, x_m):
    """The section of spheres (m, 3) of radii (m,) [m] by the plane x = ``x_m`` [m]: each
    one's (z, y) (m, 2) and the radius of its cut circle, sqrt(r^2 - (x - x_m)^2), 0 for a
    sphere the plane misses."""
    dx = np.asarray(positions[:, 0], np.float64) - x_m
    r = np.asarray(radii, np.float64)
    cut = np.sqrt(np.clip(r * r - dx * dx, 0.0, None))
    return positions[:, [2, 1]], cut


def _snapshots(frames, onset_angle_deg, radii_m, walls, section_walls=None, section_x_m=None):
    """The start, the frame nearest the onset and the last frame, as arrays for an .npz
    file (the report's snapshot figure): angle_deg (k,), positions_m (k, n, 2), speed_m_per_s
    (k, n), active (k, n), radii_m (n,), wall positions and radii. A 3D box's are its front
    view: the particles' (x, y), the wall particles' distinct (x, y) of ``walls`` (a
    box with side walls: all but those); and its section by the plane x = ``section_x_m``
    [m] across the depth (``section_walls``: every wall particle, side walls included):
    section_x_m (), section_positions_m (k, n, 2) the particles' (z, y), section_radii_m
    (k, n) the radii of their cut circles (0: not cut), wall_section_positions_m (w, 2)
    and wall_section_radii_m (w,) of the wall particles the plane cuts."""
    picks = [0]
    if onset_angle_deg is not None:
        picks.append(int(np.argmin([abs(f.angle_deg - onset_angle_deg) for f in frames])))
    picks.append(len(frames) - 1)
    chosen = [frames[i] for i in picks]
    wall_view, wall_radii = _front_view(walls.particle_positions_m, walls.particle_radii_m)
    out = {"angle_deg": np.array([f.angle_deg for f in chosen]),
           "time_s": np.array([f.time_s for f in chosen]),
           "positions_m": np.stack([f.positions_m[:, :2] for f in chosen]),
           "speed_m_per_s": np.stack([_speed(f.velocities_m_per_s) for f in chosen]),
           "active": np.stack([f.active for f in chosen]),
           "radii_m": np.asarray(radii_m, np.float32),
           "wall_positions_m": np.asarray(wall_view, np.float32),
           "wall_radii_m": np.asarray(wall_radii, np.float32)}
    if section_walls is not None:
        cuts = [_cut(f.positions_m, radii_m, section_x_m) for f in chosen]
        wpos, wcut = _cut(section_walls.particle_positions_m,
                          section_walls.particle_radii_m, section_x_m)
        out.update({"section_x_m": np.float64(section_x_m),
                    "section_positions_m": np.stack([c[0] for c in cuts]).astype(np.float32),
                    "section_radii_m": np.stack([c[1] for c in cuts]).astype(np.float32),
                    "wall_section_positions_m": np.asarray(wpos[wcut > 0], np.float32),
                    "wall_section_radii_m": np.asarray(wcut[wcut > 0], np.float32)})
    return out


def slab_depth_m(material, fidelity):
    """The periodic depth [m] of a 3D fidelity's slab, fidelity.depth_d mean diameters;
    ValueError when it is not above twice the engine's neighbour cut-off for this
    material's largest particles (a particle would meet two images of another)."""
    d = material.diameter_m
    r_max = 0.5 * material.sizes.max_diameter_m
    need_d = 2.0 * (2.0 * max(r_max, 0.5 * d) + DEFAULT_SKIN_OVER_D * d) / d
    if not fidelity.depth_d > need_d:
        raise ValueError(f"depth_d = {fidelity.depth_d!r}: the slab of {material.name} "
                         f"must be more than {need_d:.3g} mean diameters deep (twice the "
                         "neighbour cut-off of its largest particles)")
    return fidelity.depth_d * d


def walled_depth_m(material, fidelity, box):
    """The depth [m] between a 3D fidelity's side walls: fidelity.depth_d mean diameters,
    or with depth_d 0 the Code's 400/600 of the ``box``'s length."""
    return fidelity.depth_d * material.diameter_m if fidelity.depth_d else box.code_depth_m


def in_depth(box, material, fidelity):
    """The 2D ``box`` (a :class:`Box` cross-section) as ``fidelity`` builds it: itself in
    2D; in 3D a :class:`Slab` of that cross-section, :func:`slab_depth_m` deep, or with
    side walls a :class:`WalledBox`, :func:`walled_depth_m` deep. The tilting box and the
    shaking tank are both built so."""
    if fidelity.dimension == 3 and fidelity.side_walls:
        return box.walled(walled_depth_m(material, fidelity, box))
    if fidelity.dimension == 3:
        return box.extruded(slab_depth_m(material, fidelity))
    return box


def box_scene(material, fidelity):
    """(Box, ContactConstants, engine ContactModel) of the tilting box at ``fidelity``: the
    box scaled from the regulatory one (in 3D, :func:`in_depth`), the contacts softened
    only as far as its bed needs."""
    box = in_depth(Box.regulatory(fidelity.box_scale_for(material.diameter_m),
                                  material.diameter_m), material, fidelity)
    # The softening follows the bed height, the same in a slab: the column above a bottom
    # sphere weighs what a 2D column does, and in 3D it rests on about three contacts
    # below instead of two, so the static overlap bound holds with some margin.
    cc, model = material_contact(material, stiffness_scale_for(
        material, fidelity.overlap_bound, box.height_m), **fidelity.contact_options())
    return box, cc, model


def box_simulation(packing, cc, model, box, kinematics, fidelity):
    """The tilting box's Simulation of a filled ``packing``, moved by ``kinematics`` (open
    top: particles that leave the box are removed)."""
    return Simulation(packing.positions_m, packing.radii_m, cc.density_kg_per_m3, model,
                      box.walls(), domain_m=box.domain(DOMAIN_MARGIN_D * cc.diameter_m),
                      kinematics=kinematics, escape="remove", period_z_m=box.period_z_m,
                      **fidelity.engine_options())


def run_filling(material, fidelity, rate_deg_per_s, seed, pretilt=True, keep_frames=False,
                partial=None):
    """Fill, settle and tilt one box; returns a :class:`Filling`. Runs in a worker process
    (arguments are plain, picklable values). The particles are captured every
    CHECK_EVERY_DEG of tilt; the start, onset and final captures are returned as
    ``snapshots``, and with ``keep_frames`` every capture (with forces) as ``frames``.

    ``partial``: a :class:`imsbc_tool.storage.Partial`; the whole state (packing, simulation,
    trace, captures) is saved there once the box is filled, then every PARTIAL_EVERY_S of
    computing, and a saved state is continued from (the result is the same as without the
    interruption: the run after a save is the same computation)."""
    t0 = time.perf_counter()
    d = material.diameter_m
    box, cc, model = box_scene(material, fidelity)
    pretilt = pretilt and _uses_pretilt(material, fidelity, rate_deg_per_s)
    tilt = _tilt_for(rate_deg_per_s, fidelity, pretilt)
    sim_walls = box.front_walls()       # those the front view shows (all but side walls)
    state = partial.load() if partial is not None else None
    if state is None:
        packing = fill_box(box, material.sizes,
                           cc.density_kg_per_m3, model, np.random.default_rng(seed),
                           **fidelity.engine_options())
        sim = box_simulation(packing, cc, model, box, tilt.kinematics(), fidelity)
        first = sim.observe()
        rows = [(0.0, 0.0, first[O_COM_X], first[O_COM_Y], first[O_ACTIVE])
                + _depth_columns(sim, first)]
        next_check = CHECK_EVERY_DEG
        onset = None
        frames = [_frame(sim, 0.0, keep_frames)]
        elapsed_s = 0.0
    else:
        packing, sim, rows, next_check, onset, frames, elapsed_s = (state[k] for k in (
            "packing", "sim", "rows", "next_check", "onset", "frames", "elapsed_s"))
    max_rate = max(rate_deg_per_s, fidelity.pretilt_rate_deg_per_s if pretilt else 0.0)
    chunk = max(int(min(SAMPLE_DEG / max_rate, SAMPLE_MAX_S) / sim.dt), 1)

    def save():
        partial.save({"packing": packing, "sim": sim, "rows": rows, "next_check": next_check,
                      "onset": onset, "frames": frames,
                      "elapsed_s": elapsed_s + time.perf_counter() - t0})
        return time.perf_counter()

    saved_at = save() if partial is not None and state is None else time.perf_counter()

    def observe(sim, obs):
        """Record the mass centre; every CHECK_EVERY_DEG capture the particles, look for
        the onset and keep the state; stop 1 deg past the onset of a slide confirmed in
        bulk (the mass centre moved 1 d), or at the end."""
        nonlocal next_check, onset, saved_at
        angle = float(tilt.angle_deg_at(obs[O_TIME]))
        rows.append((obs[O_TIME], angle, obs[O_COM_X], obs[O_COM_Y], obs[O_ACTIVE])
                    + _depth_columns(sim, obs))
        # the end of the tilt by its time: the angle there is MAX_ANGLE_DEG only to
        # rounding (59.999... deg), so a test on the angle never ended a tilt that did
        # not slide
        done = obs[O_TIME] >= tilt.duration_s or obs[O_ACTIVE] == 0
        if angle >= next_check or done:
            next_check = angle + CHECK_EVERY_DEG
            frames.append(_frame(sim, angle, keep_frames))
            tr = np.array(rows)
            onset = detect_slide_onset(tr[:, 0], np.radians(tr[:, 1]), tr[:, 2], tr[:, 3], d,
                                       downslope=DOWNSLOPE, criteria=OnsetCriteria())
            if onset.confirmed and angle >= onset.onset_angle_deg + POST_ONSET_DEG:
                return True
            if (partial is not None and not done
                    and time.perf_counter() - saved_at >= PARTIAL_EVERY_S):
                saved_at = save()
        return done

    sim.run(chunk, observe)
    tr = np.array(rows)
    if (pretilt and onset.found
            and onset.onset_angle_deg <= fidelity.pretilt_until_deg + PRETILT_MARGIN_DEG):
        # slid during (or just after) the fast approach: repeat at the test rate throughout
        again = run_filling(material, fidelity, rate_deg_per_s, seed, pretilt=False,
                            keep_frames=keep_frames,
                            partial=None if partial is None else partial.variant("repeat"))
        return Filling(**{**again.__dict__, "pretilt_repeated": True,
                          "runtime_s": elapsed_s + time.perf_counter() - t0})
    a = sim.active_mask
    residual = None
    if onset.found and a.sum() >= 10:
        try:
            alpha = free_surface_angle(sim.pos[a][:, :2], sim.rad[a], box.length_m)
            residual = float(tilt.angle_deg_at(sim.t) + alpha)
        except ValueError:
            residual = None
    onset_angle = onset.onset_angle_deg if onset.found else None
    return Filling(
        seed=int(seed), particles=len(packing.radii_m),
        onset_angle_deg=onset_angle,
        residual_angle_deg=residual, removed_particles=int(sim.removed),
        runtime_s=elapsed_s + time.perf_counter() - t0, message=onset.message,
        sensitivity=tuple((float(th), a_deg) for th, a_deg in onset.sensitivity),
        dt_s=sim.dt, pretilt_repeated=False, confirmed=bool(onset.confirmed),
        first_slip_angle_deg=onset.first_slip_angle_deg,
        precursors=tuple((float(a_deg), float(size)) for a_deg, size in onset.precursors),
        trace=_trace(tr, d),
        snapshots=_snapshots(frames, onset_angle, packing.radii_m, sim_walls,
                             *((box.walls(), 0.5 * box.length_m) if sim.dimension == 3
                               else ())),
        frames=frames if keep_frames else [])


def _depth_columns(sim, obs):
    """The trace's columns beyond the plane: () in 2D, the mass centre along a slab's
    depth (unwrapped positions) [m] in 3D."""
    return (obs[O_COM_Z],) if sim.dimension == 3 else ()


def _trace(tr, d):
    """The trace dict of the rows ``tr`` (samples, 5 or 6) for figures and CSV."""
    out = {"time_s": tr[:, 0], "angle_deg": tr[:, 1], "com_x_m": tr[:, 2],
           "com_y_m": tr[:, 3], "particles": tr[:, 4],
           # the detector's downslope displacement [d], from its reference position
           "downslope_d": downslope_motion(tr[:, 0], np.radians(tr[:, 1]), tr[:, 2], d,
                                           downslope=DOWNSLOPE)[0]}
    if tr.shape[1] > 5:
        out["com_z_m"] = tr[:, 5]
    return out


@dataclass(frozen=True)
class FailedFilling:
    """A filling that stopped with a numerical failure: its seed, the engine's message and
    the kind of failure (:attr:`EngineError.kind`)."""
    seed: int
    error: str
    kind: str = "numerical"

    @staticmethod
    def of(seed, exc):
        return FailedFilling(seed=int(seed), error=str(exc), kind=exc.kind)

    def summary(self):
        return {"seed": self.seed, "error": self.error, "kind": self.kind}


@dataclass(frozen=True)
class TiltResult:
    """The fillings that finished (``fillings``), those that failed (``failed``), and the
    statistics of the finished ones' onsets."""
    rate_deg_per_s: float
    box_length_m: float
    box_height_m: float
    stiffness_scale: float
    fillings: list
    angle_of_repose_deg: float | None
    std_deg: float | None
    interrupted: bool
    no_onset_message: str | None
    failed: list = field(default_factory=list)
    sequential: dict | None = None     # fillings until decided: the stopping decision
    box_depth_m: float | None = None   # a 3D box's depth (period or between side walls)

    @property
    def particles(self):
        return int(round(np.mean([f.particles for f in self.fillings]))) if self.fillings else 0

    def todict(self):
        depth = {} if self.box_depth_m is None else {"box_depth_m": self.box_depth_m}
        return {"rate_deg_per_s": self.rate_deg_per_s, "box_length_m": self.box_length_m,
                "box_height_m": self.box_height_m, **depth, "particles": self.particles,
                "stiffness_scale": self.stiffness_scale,
                "fillings": [f.summary() for f in self.fillings],
                "angle_of_repose_deg": self.angle_of_repose_deg, "std_deg": self.std_deg,
                "interrupted": self.interrupted, "no_onset": self.no_onset_message,
                "failed_fillings": [f.summary() for f in self.failed],
                "fillings_rule": "auto" if self.sequential else "fixed",
                "stopped_by": (self.sequential or {}).get("stopped_by"),
                "sequential": self.sequential,
                "onset_criteria": OnsetCriteria().todict(),
                "post_onset_deg": POST_ONSET_DEG, "max_angle_deg": MAX_ANGLE_DEG}


def onset_statistics(done):
    """(mean [deg], standard deviation [deg], no-onset message) of the onset angles of the
    finished fillings ``done``: the mean and spread when every filling found an onset
    (spread None for one filling), else the message saying how many did not."""
    angles = [f.onset_angle_deg for f in done if f.onset_angle_deg is not None]
    mean = std = None
    no_onset = None
    if angles and len(angles) == len(done):
        mean = float(np.mean(angles))
        std = float(np.std(angles, ddof=1)) if len(angles) > 1 else None
    elif done:
        no_onset = (f"no onset up to {MAX_ANGLE_DEG:g} deg in {len(done) - len(angles)} of "
                    f"{len(done)} fillings")
    return mean, std, no_onset


def _filling_task(checkpoints, material, fidelity, rate_deg_per_s, seed, keep_frames):
    """run_filling through a checkpoint folder (a finished filling is read back)."""
    from ..storage import Partial, material_key
    key = {"material": material_key(material), "fidelity": fidelity.todict(),
           "rate_deg_per_s": rate_deg_per_s, "seed": seed, "keep_frames": keep_frames}
    partial = Partial(checkpoints, "tiltpart", key)
    value = checkpoints.run("tilt", key, run_filling, material, fidelity, rate_deg_per_s, seed,
                            keep_frames=keep_frames, partial=partial)
    partial.discard()
    partial.variant("repeat").discard()
    return value


AUTO = "auto"       # fillings=AUTO: run fillings until the band is decided (analysis.stopping)


def _sequential_decision(outcomes, seed, ci_deg, max_fillings, round_size, bands=True,
                         other_std_deg=None):
    """The stopping decision on the fillings finished so far: those of the first seeds,
    without a gap, in seed order (failed fillings are skipped). Returns (decision, seeds
    used) or (None, seeds) while the prefix cannot be judged yet. A finished filling without
    an onset stops the run (the angle is then 'no onset', as with a fixed number)."""
    angles, seeds = [], []
    k = seed
    while k in outcomes:
        f = outcomes[k]
        if isinstance(f, Filling):
            if f.onset_angle_deg is None:
                return "no_onset", seeds + [k]
            angles.append(f.onset_angle_deg)
        seeds.append(k)
        k += 1
    if not angles:
        return None, seeds
    d = decide(angles, ci_deg=ci_deg, max_fillings=max_fillings, round_size=round_size,
               bands=bands, other_std_deg=other_std_deg)
    if not d.stop:
        return d, seeds
    # the seeds of the fillings the decision uses (and the failed ones among them)
    used, count = [], 0
    for s_ in seeds:
        if count == d.n_fillings:
            break
        used.append(s_)
        count += isinstance(outcomes[s_], Filling)
    return d, used


def tilting_box(material, fidelity, rate_deg_per_s=TILT_RATE_DEG_PER_S, fillings=None, seed=0,
                executor=None, jobs=None, progress=None, keep_frames=False,
                checkpoints=None, ci_deg=CI_DEG, max_fillings=MAX_FILLINGS,
                other_std_deg=None):
    """Run independent fillings with seeds seed, seed+1, ...; angle of repose = mean onset
    angle, with the standard deviation (the interval and the IMSBC classification are the
    caller's, from these numbers).

    ``fillings``: a number (default: the preset's), or ``"auto"``: fillings run in rounds
    of one per worker until the sequential 95 % interval of the mean lies inside one IMSBC
    band, or its half-width is below ``ci_deg`` [deg], or (``other_std_deg`` [deg]: the
    other uncertainty components' combined standard uncertainty) the fillings no longer
    limit the combined interval, or ``max_fillings`` have run
    (:func:`imsbc_tool.analysis.stopping.decide`; the result is ``sequential``, with the
    rule that stopped it). The decision is taken at every filling count on the first
    fillings in seed order, so the fillings used, and the numbers, do not depend on the
    number of workers; a filling run beyond them in the last round is not used.

    ``executor``: any ``concurrent.futures.Executor`` (default: a local process pool of
    ``jobs`` processes, one per core). ``progress``: called as ``progress(done, total)``
    after each filling ends (finished or failed), or None. A filling that fails numerically
    is reported in ``failed`` with its seed and reason and the others go on
    (:mod:`.executors`); the statistics are those of the fillings that finished. On Ctrl-C
    (or when the pool's workers end) the fillings already finished are kept and the result
    is marked ``interrupted``. ``keep_frames``: return every capture of the particles (for
    VTK export and animation), not only the three snapshots. ``checkpoints``: a
    :class:`imsbc_tool.storage.Checkpoints`; each finished filling is stored there, and
    read back instead of rerun when it resumes.
    """
    if not (math.isfinite(rate_deg_per_s) and rate_deg_per_s > 0):
        raise ValueError(f"rate_deg_per_s = {rate_deg_per_s!r}: must be a positive number")
    auto = fillings == AUTO
    n = max_fillings if auto else (fidelity.fillings if fillings is None else int(fillings))
    if n < 1:
        raise ValueError(f"fillings = {fillings!r}: must be at least 1 or {AUTO!r}")
    # the fillings' scene, as each worker builds it: a bad slab depth fails here, once
    box, cc, _ = box_scene(material, fidelity)
    scale = cc.stiffness_scale
    workers = min(jobs or os.cpu_count() or 1, n)
    own = executor is None
    if own:
        executor = process_pool(workers)
    progress = progress or (lambda done, total: None)
    outcomes, pending, interrupted = {}, {}, False
    decision, used = None, None
    # a Grain Code cargo has no IMSBC band to decide: its fillings stop on the half-width
    bands = getattr(material.cargo, "code", "imsbc") != "grain_code"

    def submit(k):
        if checkpoints is None:
            fut = executor.submit(run_filling, material, fidelity, rate_deg_per_s, k,
                                  keep_frames=keep_frames)
        else:
            fut = executor.submit(_filling_task, checkpoints, material, fidelity,
                                  rate_deg_per_s, k, keep_frames)
        pending[fut] = k

    for k in range(workers if auto else n):      # auto: one round of one per worker
        submit(seed + k)
    next_seed = seed + len(pending)
    try:
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                k = pending.pop(fut)
                try:
                    outcomes[k] = fut.result()
                except EngineError as exc:
                    outcomes[k] = FailedFilling.of(k, exc)
                progress(len(outcomes), n)
            if not auto:
                continue
            decision, used = _sequential_decision(outcomes, seed, ci_deg, max_fillings,
                                                  workers, bands, other_std_deg)
            if decision == "no_onset" or (decision is not None and decision.stop):
                break
            while len(pending) < workers and next_seed < seed + n:
                submit(next_seed)
                next_seed += 1
    except LOST:             # Ctrl-C, the shared pool shut down, or its workers gone
        interrupted = True
        for fut, k in pending.items():
            if fut.done() and not fut.cancelled() and k not in outcomes:
                exc = fut.exception()
                if exc is None:
                    outcomes[k] = fut.result()
                elif isinstance(exc, EngineError):
                    outcomes[k] = FailedFilling.of(k, exc)
    finally:
        for fut in pending:
            fut.cancel()
        if own:
            executor.shutdown(wait=not interrupted, cancel_futures=True)
    sequential = None
    if auto and not interrupted:
        if decision is None or decision == "no_onset" or not decision.stop:
            # every seed ran (failures among them) or no onset: the decision on what there is
            if decision != "no_onset":
                decision, used = _sequential_decision(outcomes, seed, ci_deg, max_fillings,
                                                      workers, bands, other_std_deg)
        if decision == "no_onset":
            sequential = {"stopped_by": "no_onset"}
        elif decision is not None:
            sequential = {**decision.todict(), "other_std_deg": other_std_deg}
            if not decision.stop:        # attempts exhausted by failures
                sequential["stopped_by"] = "max_fillings"
        outcomes = {k: outcomes[k] for k in used}
    done = sorted((f for f in outcomes.values() if isinstance(f, Filling)), key=lambda f: f.seed)
    failed = sorted((f for f in outcomes.values() if isinstance(f, FailedFilling)),
                    key=lambda f: f.seed)
    mean, std, no_onset = onset_statistics(done)
    return TiltResult(rate_deg_per_s=float(rate_deg_per_s), box_length_m=box.length_m,
                      box_height_m=box.height_m, stiffness_scale=scale, fillings=done,
                      angle_of_repose_deg=mean, std_deg=std, interrupted=interrupted,
                      no_onset_message=no_onset, failed=failed, sequential=sequential,
                      box_depth_m=getattr(box, "depth_m", None))
