"""LAMMPS input decks of the tool's own scenes, and a LAMMPS run read back.

Export (:func:`export_tilt`, :func:`export_collision`) writes into a folder: a data file
(``atom_style sphere``: id type diameter density x y z) per filling holding the tool's
own filled packing -- the same pour, settle, strike-off and settle as
:func:`imsbc_tool.experiments.tilting_box.run_filling` at the same seed -- with the box's
wall particles as atoms of type 2 that are not integrated; an input deck whose
``pair_coeff`` is the tool's contact law at the softened modulus its run uses
(:mod:`.lammps_law`, whose differences the deck's header lists); a manifest
(``export.json``), a copy of the material file and a README with the command lines and
the cost in particle-steps.

The tilt. The tool tilts gravity in the box frame (the container frame, DESIGN.md); the
deck keeps the box fixed and turns gravity, ``fix gravity ... vector v_gx v_gy 0``, with
the tool's tilt angle theta(t) (a linear ramp of the rate over ``Tilt.ramp_s``, then the
constant rate): the container frame without its rotation terms (Euler theta'' r during
the ramp, centrifugal theta'^2 r, Coriolis 2 theta' v), whose sizes for the exported box
the header states. The box-frame mass centre of the cargo (``xcm(cargo,x)``) is printed
against time and angle to ``com_SEED.txt`` at the tool's sampling interval; the run halts
once the mass centre has moved a whole bulk-slide distance downslope (or the tilt reaches
its end) and tilts one degree further, as the tool's run stops one degree past the onset.

The import, :mod:`.lammps_import`, reads those files back into the tool's onset
detector, classification and report. The sway and heave shaking runs (moving walls, the
tool's response measure) are exported and read back by :mod:`.lammps_shake`.
"""
import json
import math
import shutil
from pathlib import Path

import numpy as np

from .. import __version__
from ..analysis import OnsetCriteria
from ..constants import STANDARD_GRAVITY
from ..experiments.tilting_box import (DOMAIN_MARGIN_D, DOWNSLOPE, MAX_ANGLE_DEG,
                                       POST_ONSET_DEG, SAMPLE_DEG, SAMPLE_MAX_S, _tilt_for,
                                       box_scene, box_simulation)
from ..engine.config import DEFAULT_SKIN_OVER_D
from ..fidelity import get_preset
from ..regulation.constants import TILT_RATE_DEG_PER_S
from ..scenes.packing import fill_box
from .lammps_law import granular_law

EXPORT_SCHEMA = "imsbc-tool/lammps-export/1"
MANIFEST = "export.json"
TILT_DECK = "in.tilt"
COLLISION_DECK = "in.collision"
WALL_TYPE = 2
# LAMMPS's speed on this project's 2-core machine, one core, for the cost estimate in the
# README [particle-steps/s] (README, Performance: 11.3 million on the 2D bed benchmark)
LAMMPS_RATE_PER_CORE = 11.3e6
COLLISION_CONTACT_TIMES = 20      # a collision deck runs this many contact times [-]
TESTS = ("tilt", "sway", "heave", "collision")
RUN_OUTPUTS = ("com_{seed}.txt", "log_{seed}.lammps", "final_{seed}.txt")   # what a run writes


def _num(x):
    """A float as LAMMPS reads it back exactly (repr: shortest round-trip form)."""
    return repr(float(x))


def data_text(title, domain, dimension, cargo_pos, cargo_rad, density, wall_pos=(),
              wall_rad=(), velocities=None):
    """A LAMMPS data file (``atom_style sphere``) [SI]: cargo atoms of type 1 (radii [m],
    positions (n, 2|3) [m]) then wall atoms of type 2, all of ``density`` [kg/m^3] (so a
    wall particle of the mean diameter weighs a mean particle); ``domain`` = (lo, hi) per
    axis [m] (2D: z is -+ half the largest diameter); ``velocities`` (n, 3) [m/s] of the
    cargo (default at rest)."""
    cargo_pos = np.asarray(cargo_pos, float)
    wall_pos = np.asarray(wall_pos, float).reshape(-1, cargo_pos.shape[1])
    n, w = len(cargo_pos), len(wall_pos)
    lines = [f"# {title}", "", f"{n + w} atoms", f"{2 if w else 1} atom types", ""]
    for axis, (lo, hi) in zip("xyz", domain):
        lines.append(f"{_num(lo)} {_num(hi)} {axis}lo {axis}hi")
    lines += ["", "Atoms # sphere", ""]
    rows = [(1, p, r) for p, r in zip(cargo_pos, cargo_rad)]
    rows += [(WALL_TYPE, p, r) for p, r in zip(wall_pos, wall_rad)]
    for i, (kind, p, r) in enumerate(rows, start=1):
        z = p[2] if dimension == 3 else 0.0
        lines.append(f"{i} {kind} {_num(2 * r)} {_num(density)} {_num(p[0])} {_num(p[1])} "
                     f"{_num(z)}")
    if velocities is not None:
        lines += ["", "Velocities", ""]
        for i, v in enumerate(np.asarray(velocities, float), start=1):
            lines.append(f"{i} {_num(v[0])} {_num(v[1])} {_num(v[2])} 0.0 0.0 0.0")
    return "\n".join(lines) + "\n"


def _header(lines):
    return "\n".join("# " + ln if ln else "#" for ln in lines) + "\n"


def _check_dir(out_dir):
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out


def _law_lines(law):
    return ["pair_style      granular",
            f"pair_coeff      * * {law.pair_coeff()}"]


def tilt_angle_expression(tilt):
    """The LAMMPS equal-style formula of the tool's tilt angle theta(time) [rad] for a
    :class:`~imsbc_tool.scenes.motions.Tilt` without hold or fast approach: the rate ramps
    linearly from 0 over ramp_s, then stays constant, the angle capped at its maximum
    (the tool also ramps the rate down over the last ramp_s; the cap reaches the maximum
    0.5 ramp_s earlier, at the end of a tilt that found nothing)."""
    if tilt.hold_s or tilt.pretilt_until_deg:
        raise ValueError("tilt_angle_expression: a tilt with a hold or a fast approach is "
                         "not exported")
    w, ramp, top = math.radians(tilt.rate_deg_per_s), tilt.ramp_s, math.radians(
        tilt.max_angle_deg)
    raw = (f"(time<{_num(ramp)})*0.5*{_num(w)}*time*time/{_num(ramp)}"
           f"+(time>={_num(ramp)})*{_num(w)}*(time-{_num(0.5 * ramp)})")
    # LAMMPS 2021 has no two-argument min(): the cap as a sum of two booleans
    return f"({raw})*(({raw})<{_num(top)})+{_num(top)}*(({raw})>={_num(top)})"


def frame_terms(tilt, box):
    """Sizes of the container-frame terms the deck leaves out [m/s^2] for a tilt of
    ``box``: the Euler term theta'' r during the ramp, centrifugal theta'^2 r, and Coriolis
    2 theta' v for a grain moving at 0.1 m/s (r the box's diagonal from the pivot)."""
    w = math.radians(tilt.rate_deg_per_s)
    r = math.hypot(box.length_m, box.height_m)
    return {"euler_m_per_s2": w / tilt.ramp_s * r, "centrifugal_m_per_s2": w * w * r,
            "coriolis_at_0p1_m_per_s_m_per_s2": 2.0 * w * 0.1}


def deck_preamble(head, dimension, law, skin, dt):
    """The lines every exported deck of a filled box starts with: the header ``head``, SI
    units, ``dimension``, spheres read from filling_${seed}.data (cargo type 1, walls
    WALL_TYPE), the contact ``law``, the neighbour list (``skin`` [m], wall pairs
    excluded), the step ``dt`` [s] and the cargo's integration."""
    return [_header(head).rstrip("\n"),
            "units           si",
            f"dimension       {dimension}",
            "atom_style      sphere",
            "boundary        f f p",
            "comm_modify     vel yes",
            "read_data       filling_${seed}.data",
            "group           cargo type 1",
            f"group           walls type {WALL_TYPE}",
            *_law_lines(law),
            f"neighbor        {_num(skin)} bin",
            f"neigh_modify    delay 0 every 1 check yes exclude type {WALL_TYPE} {WALL_TYPE}",
            f"timestep        {_num(dt)}",
            "fix             integrate cargo nve/sphere"]


def _tilt_deck(material, fidelity, law, tilt, box, dt, d, chunk, dimension, notes):
    max_steps = int(math.ceil(tilt.duration_s / dt))
    post_steps = int(math.ceil(POST_ONSET_DEG / tilt.rate_deg_per_s / dt))
    skin = DEFAULT_SKIN_OVER_D * d
    bulk_d = OnsetCriteria().bulk_d
    terms = frame_terms(tilt, box)
    head = [f"LAMMPS deck written by imsbc_tool {__version__}: the virtual IMSBC tilting box",
            f"material: {material.name} ({material.path}); fidelity {fidelity.name}; "
            f"{dimension}D; box {box.length_m * 1e3:.4g} x {box.height_m * 1e3:.4g} mm",
            "run:  mpirun -np N lmp -in in.tilt -var seed S -log log_S.lammps",
            "reads filling_S.data (the tool's filled packing, seed S: cargo type 1, wall "
            "particles type 2, not integrated)",
            "writes com_S.txt (time_s angle_deg com_x_m com_y_m particles: box-frame mass "
            "centre of the cargo) and final_S.txt (the cargo at the end)", "",
            "Contact law (the tool's, mapped; see imsbc_tool/export/lammps_law.py):"]
    head += [f"  - {n}" for n in law.notes + tuple(notes)]
    head += ["", "Container frame: gravity turned in the fixed box's frame (fix gravity with "
             "variables); left out: Euler term theta'' r <= "
             f"{terms['euler_m_per_s2']:.3g} m/s^2 during the first {tilt.ramp_s:g} s, "
             f"centrifugal theta'^2 r <= {terms['centrifugal_m_per_s2']:.3g} m/s^2, Coriolis "
             f"2 theta' v = {terms['coriolis_at_0p1_m_per_s_m_per_s2']:.3g} m/s^2 at 0.1 m/s "
             f"(g = {STANDARD_GRAVITY} m/s^2)",
             f"the tilt: {tilt.rate_deg_per_s:g} deg/s (rate ramped in over {tilt.ramp_s:g} s) "
             f"up to {tilt.max_angle_deg:g} deg; stops {POST_ONSET_DEG:g} deg after the mass "
             f"centre moved {bulk_d:g} d downslope (d = {d:.6g} m)"]
    lines = deck_preamble(head, dimension, law, skin, dt)
    if dimension == 2:
        lines.append("fix             plane cargo enforce2d")
    lines += [f"variable        theta equal \"{tilt_angle_expression(tilt)}\"",
              "variable        gx equal -sin(v_theta)",
              "variable        gy equal -cos(v_theta)",
              f"fix             gravity cargo gravity {_num(STANDARD_GRAVITY)} vector v_gx "
              "v_gy 0.0",
              "variable        t equal time",
              "variable        deg equal v_theta*180.0/PI",
              "variable        cx equal xcm(cargo,x)",
              "variable        cy equal xcm(cargo,y)",
              "variable        n equal count(cargo)",
              "variable        x0 equal $(v_cx)",
              f"variable        slid equal {DOWNSLOPE}*(v_cx-v_x0)/{_num(d)}",
              "thermo_style    custom step time v_deg v_cx v_cy v_n v_slid",
              f"thermo          {chunk * 100}",
              "thermo_modify   lost ignore norm no",
              "print           \"# time_s angle_deg com_x_m com_y_m particles\" "
              "file com_${seed}.txt screen no",
              "print           \"0 0 $(v_cx:%.12e) $(v_cy:%.12e) ${n}\" append com_${seed}.txt "
              "screen no",
              f"fix             out all print {chunk} \"${{t}} ${{deg}} ${{cx}} ${{cy}} ${{n}}\" "
              "append com_${seed}.txt screen no",
              f"fix             stop all halt {chunk} v_slid > {bulk_d:g} error continue",
              f"run             {max_steps}",
              "unfix           stop",
              f"if              \"${{deg}} < {tilt.max_angle_deg - 1e-6:.6f}\" then "
              f"\"run {post_steps}\"",
              "write_dump      cargo custom final_${seed}.txt id x y z radius vx vy "
              "modify sort id"]
    return "\n".join(lines) + "\n", max_steps, post_steps


def _fill_one(material, fidelity, seed, rate_deg_per_s):
    """The tool's filled box of ``seed`` (the same fill as run_filling): (positions (n, 2|3)
    [m], radii (n,) [m], the time step [s] of the tool's tilt at ``rate_deg_per_s``)."""
    box, cc, model = box_scene(material, fidelity)
    packing = fill_box(box, material.sizes, cc.density_kg_per_m3, model,
                       np.random.default_rng(seed), **fidelity.engine_options())
    tilt = _tilt_for(rate_deg_per_s, fidelity, pretilt=False)
    sim = box_simulation(packing, cc, model, box, tilt.kinematics(), fidelity)
    return np.asarray(packing.positions_m), np.asarray(packing.radii_m), float(sim.dt)


def export_tilt(material, fidelity, seeds, out_dir, rate_deg_per_s=TILT_RATE_DEG_PER_S,
                executor=None, progress=None):
    """Write the tilting box of ``material`` at ``fidelity`` for the fillings ``seeds``
    into ``out_dir`` (see the module docstring); returns the manifest dictionary.
    ``executor``: a ``concurrent.futures.Executor`` for the fills (default: in this
    process). ValueError for a law that does not map (:func:`.lammps_law.granular_law`)."""
    if not (math.isfinite(rate_deg_per_s) and rate_deg_per_s > 0):
        raise ValueError(f"--rate-deg-per-s {rate_deg_per_s!r}: must be a positive number")
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("--fillings: at least one filling")
    box, cc, _ = box_scene(material, fidelity)
    law = granular_law(cc, bed_height_m=box.height_m, source=material.path)
    for s in seeds:
        for name in RUN_OUTPUTS:
            stale = Path(out_dir) / name.format(seed=s)
            if stale.exists():
                raise ValueError(f"--out {out_dir}: holds {stale.name}, a LAMMPS run of an "
                                 "earlier export, which import-lammps would read with this "
                                 "one's numbers: choose an empty folder or remove it")
    out = _check_dir(out_dir)
    d = cc.diameter_m
    dimension = fidelity.dimension
    tilt = _tilt_for(rate_deg_per_s, fidelity, pretilt=False)
    walls = box.walls()
    x0, y0, *rest = box.domain(DOMAIN_MARGIN_D * d)
    if dimension == 3:
        z0, x1, y1, z1 = rest
    else:
        x1, y1 = rest
        r_max = 0.5 * material.sizes.max_diameter_m
        z0, z1 = -max(r_max, 0.5 * d) * 1.01, max(r_max, 0.5 * d) * 1.01
    domain = ((x0, x1), (y0, y1), (z0, z1))
    if executor is None:
        fills = [_fill_one(material, fidelity, s, rate_deg_per_s) for s in seeds]
    else:
        futures = [executor.submit(_fill_one, material, fidelity, s, rate_deg_per_s)
                   for s in seeds]
        fills = [f.result() for f in futures]
    particles = {}
    dt = None
    for seed, (pos, rad, dt_seed) in zip(seeds, fills):
        dt = dt_seed if dt is None else min(dt, dt_seed)
        text = data_text(f"imsbc_tool {material.name}: tilting box filling seed {seed}",
                         domain, dimension, pos, rad, cc.density_kg_per_m3,
                         walls.particle_positions_m, walls.particle_radii_m)
        (out / f"filling_{seed}.data").write_text(text)
        particles[seed] = len(rad)
        if progress:
            progress(len(particles), len(seeds))
    chunk = max(int(min(SAMPLE_DEG / rate_deg_per_s, SAMPLE_MAX_S) / dt), 1)
    notes = [f"time step {dt:.6g} s, the tool's own for this scene"]
    deck, max_steps, post_steps = _tilt_deck(material, fidelity, law, tilt, box, dt, d, chunk,
                                             dimension, notes)
    (out / TILT_DECK).write_text(deck)
    shutil.copyfile(material.path, out / "material.yaml")
    manifest = {
        "schema": EXPORT_SCHEMA, "test": "tilt", "tool_version": __version__,
        "material": {"name": material.name, "file": str(material.path),
                     "sha256": material.sha256},
        "fidelity": {"preset": fidelity.name,
                     **{k: v for k, v in fidelity.todict().items() if k != "name"}},
        "dimension": dimension, "seeds": seeds, "particles": {str(k): v for k, v in
                                                             particles.items()},
        "wall_particles": int(len(walls.particle_radii_m)),
        "rate_deg_per_s": float(rate_deg_per_s), "ramp_s": tilt.ramp_s,
        "max_angle_deg": MAX_ANGLE_DEG, "post_onset_deg": POST_ONSET_DEG,
        "dt_s": dt, "sample_steps": chunk, "max_steps": max_steps, "post_steps": post_steps,
        "diameter_m": d, "downslope": DOWNSLOPE, "box_length_m": box.length_m,
        "box_height_m": box.height_m, "stiffness_scale": cc.stiffness_scale,
        "law": law.todict(), "frame_terms": frame_terms(tilt, box),
        "particle_steps_max": {str(k): v * (max_steps + post_steps)
                               for k, v in particles.items()},
    }
    (out / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    (out / "README.md").write_text(_readme(manifest))
    return manifest


def _readme(m):
    n = max(m["particles"].values())
    steps = m["max_steps"] + m["post_steps"]
    # a slide near 20 deg ends the run after about a third of the steps to 60 deg
    typical = int(steps * (20.0 + m["post_onset_deg"]) / m["max_angle_deg"])
    hours = n * steps / LAMMPS_RATE_PER_CORE / 3600.0
    runs = "\n".join(f"    mpirun -np 2 lmp -in {TILT_DECK} -var seed {s} -log log_{s}.lammps"
                     for s in m["seeds"])
    return "\n".join([
        f"# LAMMPS export: the virtual tilting box of {m['material']['name']}", "",
        f"Written by imsbc_tool {m['tool_version']} (`imsbc-tool export-lammps`): fidelity "
        f"{m['fidelity']['preset']}, {m['dimension']}D, box {m['box_length_m'] * 1e3:.4g} x "
        f"{m['box_height_m'] * 1e3:.4g} mm, Young's modulus softened by "
        f"{m['stiffness_scale']:.4g} (as the tool's own run), time step {m['dt_s']:.4g} s, "
        f"tilt {m['rate_deg_per_s']:g} deg/s.", "",
        "Each filling (seed) is one run on N MPI ranks (Debian's `lammps` package has the "
        "GRANULAR package `pair_style granular` needs; `lmp -h` lists it):", "", runs, "",
        "Each writes `com_S.txt` (time, angle, box-frame mass centre), `log_S.lammps` and "
        "`final_S.txt`. Then", "", "    imsbc-tool import-lammps THIS_FOLDER --out REPORT_DIR",
        "", "runs the tool's onset detector, classification and report on them.", "",
        f"Cost: {n} particles (and {m['wall_particles']} fixed wall particles) x {steps:,} "
        f"steps up to {m['max_angle_deg']:g} deg = {n * steps:.3g} particle-steps per filling "
        f"at most; a slide near 20 deg ends the run after about {typical:,} steps "
        f"({n * typical:.3g} particle-steps). At {LAMMPS_RATE_PER_CORE / 1e6:g} million "
        "particle-steps per second per core (LAMMPS on this project's machine, README: "
        f"Performance) the longest run takes about {hours:.2g} core-hours.", "",
        f"The contact law's mapping, and where it differs from the tool's, is at the top of "
        f"`{TILT_DECK}` and in `export.json` (`law.notes`).", ""])


def export_collision(material, out_dir, speed_m_per_s=None, stiffness_scale=1.0):
    """Write a head-on collision of two mean particles of ``material`` at ``speed_m_per_s``
    [m/s] (default the material's reference speed) with the tool's law at
    ``stiffness_scale``, into ``out_dir``: ``in.collision`` and ``collision.data``; the run
    writes ``collision.txt`` (the two velocities after the contact). Returns the manifest,
    which holds the tool's own restitution of the same collision (engine and ODE)."""
    from ..experiments.collision import head_on_collision
    v = material.restitution_speed_m_per_s if speed_m_per_s is None else float(speed_m_per_s)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"--speed {speed_m_per_s!r}: must be a speed > 0 m/s")
    cc = material.contact_constants(stiffness_scale)
    law = granular_law(cc, source=material.path)
    tool = head_on_collision(material, v, stiffness_scale=stiffness_scale)
    out = _check_dir(out_dir)
    r = cc.mean_radius_m
    gap = 0.75 * v * tool.dt_s
    pos = np.array([[-r - gap, 0.0, 0.0], [r + gap, 0.0, 0.0]])
    vel = np.array([[0.5 * v, 0.0, 0.0], [-0.5 * v, 0.0, 0.0]])
    domain = ((-8 * r, 8 * r), (-2 * r, 2 * r), (-2 * r, 2 * r))
    (out / "collision.data").write_text(data_text(
        f"imsbc_tool {material.name}: head-on collision at {v:g} m/s", domain, 3, pos,
        [r, r], cc.density_kg_per_m3, velocities=vel))
    steps = int(COLLISION_CONTACT_TIMES * tool.contact_time_reference_s / tool.dt_s) + 10
    head = [f"LAMMPS deck written by imsbc_tool {__version__}: two mean particles of "
            f"{material.name} colliding head-on at {v:g} m/s (no gravity)",
            "run:  lmp -in in.collision -log log_collision.lammps",
            "writes collision.txt: vx of both particles after the contact [m/s]; the "
            "restitution is (vx2 - vx1) / v", "", "Contact law:"]
    head += [f"  - {n}" for n in law.notes]
    lines = [_header(head).rstrip("\n"), "units           si", "dimension       3",
             "atom_style      sphere", "atom_modify     map array", "boundary        f f f",
             "comm_modify     vel yes", "read_data       collision.data", *_law_lines(law),
             f"neighbor        {_num(0.25 * 2 * r)} bin",
             "neigh_modify    delay 0 every 1 check yes", f"timestep        {_num(tool.dt_s)}",
             "fix             integrate all nve/sphere", f"run             {steps}",
             "print           \"$(vx[1]:%.15e) $(vx[2]:%.15e)\" file collision.txt screen no"]
    (out / COLLISION_DECK).write_text("\n".join(lines) + "\n")
    manifest = {"schema": EXPORT_SCHEMA, "test": "collision", "tool_version": __version__,
                "material": {"name": material.name, "file": str(material.path),
                             "sha256": material.sha256},
                "speed_m_per_s": v, "stiffness_scale": stiffness_scale, "dt_s": tool.dt_s,
                "steps": steps, "restitution_material": material.restitution,
                "restitution_tool_engine": tool.restitution,
                "restitution_tool_ode": tool.restitution_reference, "law": law.todict()}
    (out / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    (out / "README.md").write_text(
        f"# LAMMPS export: head-on collision of {material.name} at {v:g} m/s\n\n"
        f"    lmp -in {COLLISION_DECK} -log log_collision.lammps\n\n"
        f"writes collision.txt (vx of both particles after the contact); restitution = "
        f"(vx2 - vx1) / {v:g}. The tool gives {tool.restitution:.5f} (its engine) and "
        f"{tool.restitution_reference:.5f} (ODE); the material file {material.restitution:g} "
        f"at {material.restitution_speed_m_per_s:g} m/s. Cost: 2 particles x {steps} steps.\n")
    return manifest


def export_fidelity(preset="standard", full_box=False, dimension=2, depth_d=None):
    """The fidelity of an export: a preset, or (``full_box``) the Code's full 600 x 200 mm
    cross-section at the real modulus with the reference preset's time step; in 3D a slab
    ``depth_d`` mean diameters deep (:meth:`Fidelity.in_3d`)."""
    from dataclasses import replace
    fid = get_preset("reference" if full_box else preset)
    if full_box:
        fid = replace(fid, name="full_box", box_scale=1.0, overlap_bound=None)
    if dimension == 3:
        fid = fid.in_3d(depth_d)
    elif depth_d is not None:
        raise ValueError(f"--depth-d {depth_d!r}: only with --dimension 3")
    return fid


def export(material, test, fidelity, out_dir, seeds=(0,), speed_m_per_s=None,
           rate_deg_per_s=TILT_RATE_DEG_PER_S, executor=None, progress=None,
           frequency_hz=None, amplitude_m=0.10, fill_fraction=0.5, measure_cycles=None):
    """Dispatch of ``export-lammps --test``: ``tilt`` (:func:`export_tilt`),
    ``collision`` (:func:`export_collision`, at the fidelity's stiffness of the tilting
    box), ``sway`` or ``heave`` (:func:`.lammps_shake.export_shake`: one run at
    ``frequency_hz`` [Hz] and ``amplitude_m`` [m], the tank filled to ``fill_fraction``,
    the first of ``seeds``, ``measure_cycles`` None: the tool's)."""
    if test == "tilt":
        return export_tilt(material, fidelity, seeds, out_dir, rate_deg_per_s=rate_deg_per_s,
                           executor=executor, progress=progress)
    if test == "collision":
        _, cc, _ = box_scene(material, fidelity)
        return export_collision(material, out_dir, speed_m_per_s=speed_m_per_s,
                                stiffness_scale=cc.stiffness_scale)
    if test in ("sway", "heave"):
        from ..experiments.shaking import MEASURE_CYCLES
        from .lammps_shake import export_shake
        seeds = [int(s) for s in seeds]
        if len(seeds) != 1:
            raise ValueError(f"--fillings {len(seeds)}: --test {test} exports one bed "
                             "(one seed); allowed: --fillings 1")
        return export_shake(material, fidelity, test, frequency_hz, out_dir,
                            amplitude_m=amplitude_m, fill_fraction=fill_fraction,
                            seed=seeds[0],
                            measure_cycles=(MEASURE_CYCLES if measure_cycles is None
                                            else measure_cycles))
    raise ValueError(f"--test {test!r}: must be one of {', '.join(TESTS)}")
