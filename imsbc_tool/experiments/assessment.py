"""The assessment: the tests ``assess`` runs on one material, as a results dictionary
(schema ``imsbc-tool/results/1``). No files are written here."""
import math
import os
import time
from concurrent.futures import BrokenExecutor, ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from .. import __version__, contact_theory
from ..engine import EngineError
from ..fidelity import Fidelity, get_preset
from ..regulation import classify, moisture_gate, tilting_box_scope
from ..regulation.constants import (GRAIN_CODE_CONTEXT, GROUPS_LIABLE_TO_LIQUEFY,
                                    TILT_MAX_PARTICLE_SIZE_MM, TILT_RATE_DEG_PER_S)
from .collision import head_on_collision
from .executors import LOST, WORKER_LOST_MESSAGE, process_pool, stop_workers, worker_processes
from .shaking import (MEASURE_CYCLES, MIN_BED_LAYERS, RAMP_CYCLES, SEED_FIGURE_FREQUENCIES_HZ,
                      SharedFills, critical_frequency_search, frequency_for_gamma, gamma,
                      shake_stiffness_scale, tank_for)
from ..analysis.stopping import CI_DEG, MAX_FILLINGS
from ..analysis.box_size import box_component, box_note
from ..analysis.dimension import dimension_component, dimension_note
from ..analysis.uncertainty import (fidelity_component, fillings_component,
                                    uncertainty_section, INTERVAL_COMBINED)
from ..fidelity import BOX_LENGTH_M, PRESETS
from .sensitivity import sensitivity as input_sensitivity
from .tilting_box import tilting_box

RESULTS_SCHEMA = "imsbc-tool/results/1"
SEARCH_POINTS_PER_ROUND = 1   # bisection (see assess)
INTERRUPT_WAIT_S = 60.0   # after Ctrl-C, wait this long for each test to hand back what it has
AVAILABLE_TESTS = ("tilt", "sway", "heave")
SHAKING_TESTS = ("sway", "heave")
SEQUENTIAL_INTERVAL_METHOD = ("sequential repeated-t interval (Pocock-type, valid for fillings "
                              "run until decided; analysis.stopping)")


# impact speeds of the restitution figure [m/s]: the range a settling or sliding bed sees
RESTITUTION_CURVE_SPEEDS_M_PER_S = (0.01, 0.03, 0.1, 0.3, 1.0, 3.0)


@dataclass
class Outputs:
    """What an assessment produced besides the results dictionary: ``traces`` (name ->
    equal-length columns, written as CSV), ``snapshots`` (name -> arrays, written as .npz)
    and ``frames`` (filling seed -> list of tilting_box.Frame, for VTK and animation; empty
    unless asked for)."""
    traces: dict = field(default_factory=dict)
    snapshots: dict = field(default_factory=dict)
    frames: dict = field(default_factory=dict)


def restitution_curve(material, stiffness_scale, speeds_m_per_s=RESTITUTION_CURVE_SPEEDS_M_PER_S):
    """Restitution against impact speed: the engine's head-on collision of two mean
    particles and the ODE solve of the same contact law, at ``stiffness_scale``. A speed
    whose collision the engine cannot resolve at that stiffness (the contacts of a shallow
    box are so soft that a fast impact passes the overlap guard) is listed in ``failed``
    with the reason, its ``simulated`` value None: this figure is not worth failing an
    assessment for, and none of the tests collides that fast."""
    cc = material.contact_constants(stiffness_scale)
    dense = np.geomspace(min(speeds_m_per_s), max(speeds_m_per_s), 40)
    ode = [contact_theory.collision(cc.k_mean_n_per_m1p5, cc.m_eff_mean_kg, cc.damping_a_s,
                                     v).restitution
           for v in dense]
    sims, failed = [], []
    for v in speeds_m_per_s:
        try:
            sims.append(head_on_collision(material, v,
                                          stiffness_scale=stiffness_scale).restitution)
        except EngineError as exc:
            sims.append(None)
            failed.append({"speed_m_per_s": v, "error": str(exc)})
    return {"stiffness_scale": stiffness_scale, "failed": failed,
            "reference_speed_m_per_s": material.restitution_speed_m_per_s,
            "reference_restitution": material.restitution,
            "speed_m_per_s": list(speeds_m_per_s), "simulated": sims,
            "ode_speed_m_per_s": dense.tolist(), "ode": ode}


def _installed_version():
    """The imsbc_tool version of the installed package's metadata (None when not installed)."""
    from importlib import metadata
    try:
        return metadata.version("imsbc_tool")
    except metadata.PackageNotFoundError:
        return None


def source_dirty(root):
    """Whether the git checkout at ``root`` has tracked files that differ from its commit,
    outside its reports/ folder: the reports an assessment writes there are its output, not
    its source (True also when git cannot tell)."""
    import subprocess
    done = subprocess.run(["git", "-C", str(root), "status", "--porcelain",
                           "--untracked-files=no", "--", ".", ":(exclude)reports"],
                          capture_output=True, text=True, timeout=5, check=False)
    return done.returncode != 0 or bool(done.stdout.strip())


def provenance():
    """Where and with what a result was computed: the date (UTC, ISO 8601), the git commit
    of the tool's source tree when it is a checkout (None for an installed copy), the
    versions of Python, numpy and numba, and the core count."""
    import datetime
    import platform
    import subprocess

    import numba
    commit = describe = None
    try:
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        done = subprocess.run(["git", "-C", root, "rev-parse", "HEAD"], capture_output=True,
                              text=True, timeout=5, check=False)
        if done.returncode == 0 and len(done.stdout.strip()) == 40:
            commit = done.stdout.strip()
            done = subprocess.run(["git", "-C", root, "describe", "--always"],
                                  capture_output=True, text=True, timeout=5, check=False)
            describe = done.stdout.strip() if done.returncode == 0 else None
            if describe and source_dirty(root):
                describe += "-dirty"
    except (OSError, subprocess.SubprocessError):
        commit = None
    return {"date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "commit": commit, "git_describe": describe, "tool": _installed_version(),
            "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__, "cpu_count": os.cpu_count()}


def _shaking(material, fid, axis, amplitude_m, fill_fraction, seed, pool, points_per_round,
             checkpoints=None, fills=None):
    """One axis's critical-frequency search on ``pool`` as the results dictionary's section,
    and the mass-centre traces of the seed's figure frequencies. A numerical failure of a
    run ends the search: the section says so (``failed``, ``error``) and the other tests go
    on; the runs that finished are in the checkpoints."""
    box = tank_for(material, fid)
    bed_m = fill_fraction * box.height_m
    layers = bed_m / material.diameter_m
    base = {"amplitude_m": amplitude_m, "fill_fraction": fill_fraction,
            "tank_length_m": box.length_m, "tank_height_m": box.height_m,
            "dimension": fid.dimension,
            **({"tank_depth_m": box.depth_m, "side_walls": box.side_walls}
               if fid.dimension == 3 else {})}
    if layers < MIN_BED_LAYERS:
        reason = (f"not run: the {box.length_m * 1e3:.0f} x {box.height_m * 1e3:.0f} mm tank "
                  f"filled to {fill_fraction:g} holds a bed of "
                  f"{bed_m * 1e3:.0f} mm, {layers:.1f} layers of {material.diameter_m * 1e3:g} mm "
                  f"grains; at least {MIN_BED_LAYERS:g} layers are needed for a bulk response")
        return {"in_scope": False, "reason": reason, "message": reason,
                "critical_frequency_hz": None, **base, "sweep": []}, {}
    try:
        search, runs = critical_frequency_search(
            material, fid, axis, amplitude_m=amplitude_m, fill_fraction=fill_fraction,
            seed=seed, executor=pool, points_per_round=points_per_round,
            checkpoints=checkpoints, fills=fills)
    except EngineError as exc:
        return {"in_scope": True, "failed": True, "error": str(exc), "kind": exc.kind,
                "message": f"failed: {exc}", "critical_frequency_hz": None, **base,
                "sweep": []}, {}
    f_c = search.critical_frequency_hz
    scales = [shake_stiffness_scale(material, fid, amplitude_m, f, fill_fraction)
              for f in runs]
    section = {
        "in_scope": True, **base,
        "particles": next(iter(runs.values())).particles,
        # each run's contacts are softened for its own frequency (shake_scene)
        "stiffness_scale_range": [min(scales), max(scales)],
        "ramp_cycles": RAMP_CYCLES, "measure_cycles": MEASURE_CYCLES,
        "critical_frequency_hz": f_c,
        "critical_gamma": None if f_c is None else gamma(amplitude_m, f_c),
        "threshold_d": search.threshold, "tolerance_hz": search.tolerance_hz,
        "bracket_hz": list(search.bracket_hz), "message": search.message,
        "search": "sweep" if search.anchor_hz is None else "anchored",
        "search_anchor_hz": search.anchor_hz,
        "search_anchor_gamma": (None if search.anchor_hz is None
                                else gamma(amplitude_m, search.anchor_hz)),
        # the anchored search's first pair: anchor (1 - below), anchor (1 + above)
        "search_pair_rel": None if search.anchor_rel is None else list(search.anchor_rel),
        "response": "vertical" if axis == "heave" else "horizontal",
        "sweep": [{"frequency_hz": f, "response_d": r.response_d,
                   "response_vertical_d": r.response_vertical_d, "runtime_s": r.runtime_s}
                  for f, r in sorted(runs.items())]}
    if axis == "heave":
        section["theory_frequency_hz"] = frequency_for_gamma(amplitude_m, 1.0)
    traces = {f"{axis}_{f:g}hz": run.trace for f, run in runs.items()
              if any(abs(f - g) < 1e-9 for g in SEED_FIGURE_FREQUENCIES_HZ)}
    return section, traces


# the largest tank with side walls offered for shaking: the Code's 400/600 depth of the
# seed's 192 mm tank is 128 mm, about 60,000 spheres of 3 mm, days of a 2-core machine
MAX_WALLED_TANK_DEPTH_D = 24.0


def check_tank(material, fid, shaking=SHAKING_TESTS):
    """ValueError naming the setting, its value and what is allowed when the shaking tank
    of ``material`` at ``fid`` cannot be built: a slab too shallow for the cargo's largest
    particles, or side walls at the Code's depth or deeper than MAX_WALLED_TANK_DEPTH_D."""
    tests = " and ".join(shaking)
    if fid.side_walls and not 0 < fid.depth_d <= MAX_WALLED_TANK_DEPTH_D:
        depth = ("0 (the Code's 400/600 of the tank's length)" if fid.depth_d == 0
                 else f"{fid.depth_d:g}")
        raise ValueError(f"depth_d = {depth} (--depth-d) with side walls for the {tests} "
                         f"test: the tank between side walls that far apart is too large to "
                         f"shake here; give --depth-d D with 3 <= D <= "
                         f"{MAX_WALLED_TANK_DEPTH_D:g} mean diameters, or ask for the tilt "
                         "alone (--tests tilt)")
    tank_for(material, fid)


def failures(results):
    """Every task of an assessment that failed numerically: [{"test", "seed", "error",
    "kind"}] (a tilt filling carries its own seed, a search the seed of its bed)."""
    out = [{"test": "tilt", **f} for f in (results.get("tilt") or {}).get("failed_fillings", [])]
    for axis in ("sway", "heave"):
        section = results.get(axis) or {}
        if section.get("failed"):
            out.append({"test": axis, "seed": results["seed"], "error": section["error"],
                        "kind": section["kind"]})
    return out


def _timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    return fn(*args, **kwargs), time.perf_counter() - t0


NO_TRADE_NOTE = ("No trade study was given (assess --trade-study TRADE.json): the fidelity "
                 "preset's error against a finer one is not counted.")


def _no_sensitivity_note(keys):
    return (f"The material file states uncertainties of {', '.join(keys)}, but --sensitivity "
            "was not asked: the angle's response to them is not counted.")


def tilt_section(tilt, beam_m, code="imsbc", components=(), notes=(), inputs=None):
    """The results dictionary's tilt section of a :class:`.tilting_box.TiltResult`: its
    numbers, the 95 % interval of the mean onset and, for a cargo carried under the IMSBC
    Code (``code``), its classification (for a ship's beam ``beam_m`` [m], or None), made
    here from the experiment's result. A Grain Code cargo gets the interval and the Grain
    Code's context instead of a band.

    ``uncertainty``: the complete uncertainty (:mod:`imsbc_tool.analysis.uncertainty`): the
    fillings' component and ``components`` (the fidelity's, the inputs'), with ``notes``
    (what is not counted) and the sensitivity runs' ``inputs``. With components beyond the
    fillings, the classification is made on the combined interval (its interval_method
    ``gum_combined``), so a band it cannot decide is borderline; ``ci95_deg`` stays the
    interval of the mean over the fillings."""
    section = {"in_scope": True, **tilt.todict(), "classification": None, "ci95_deg": None,
               "uncertainty": None}
    if code == "grain_code":
        section["grain_code"] = GRAIN_CODE_CONTEXT
    if tilt.angle_of_repose_deg is not None:
        n = len(tilt.fillings)
        seq = tilt.sequential or {}
        interval = None
        if seq.get("ci95_deg"):      # fillings until decided: the sequential interval
            interval = (seq["ci95_deg"], SEQUENTIAL_INTERVAL_METHOD, seq["t_factor"])
        cls = classify(tilt.angle_of_repose_deg, std_deg=tilt.std_deg, beam_m=beam_m,
                       cohesive=False, n=n if n > 1 else None, interval=interval).todict()
        section["ci95_deg"] = cls.get("ci95_deg")
        notes = list(notes)
        comps = []
        if tilt.std_deg is not None and n > 1:
            comps.append(fillings_component(tilt.std_deg, n, seq if interval else None))
        else:
            notes.insert(0, "One filling: the spread between fillings is not known and not "
                            "counted; run more fillings.")
        comps += list(components)
        unc = uncertainty_section(tilt.angle_of_repose_deg, comps, notes,
                                  beam_m=beam_m, bands=code != "grain_code")
        unc["inputs"] = inputs
        section["uncertainty"] = unc
        if len(comps) > 1 or (comps and comps[0].kind != "fillings"):
            cls = classify(tilt.angle_of_repose_deg, std_deg=unc["std_deg"], beam_m=beam_m,
                           cohesive=False, interval=(tuple(unc["ci95_deg"]), INTERVAL_COMBINED,
                                                     unc["half_width_deg"] / unc["std_deg"]
                                                     if unc["std_deg"] else 0.0)).todict()
        if code != "grain_code":
            section["classification"] = cls
    return section


def _preset_of(fid):
    """(preset name, None) when ``fid`` is a preset as defined, else (name, why not)."""
    preset = PRESETS.get(fid.name)
    if preset is not None and fid == preset:
        return fid.name, None
    if preset is not None and fid.dimension == 3:
        return fid.name, f"this assessment runs '{fid.name}' as a 3D slab"
    return fid.name, f"this assessment's fidelity '{fid.name}' is not a preset as defined"


def uncertainty_context(material, fid, rate_deg_per_s, trade_study=None,
                        trade_study_file=None, sensitivity=False):
    """(components, notes) known before the tilt runs: the fidelity's error from
    ``trade_study`` (a trade.json dictionary, named ``trade_study_file``), or the note
    saying why it is not counted, and the notes on the stated input uncertainties."""
    components, notes = [], []
    if trade_study is None:
        notes.append(NO_TRADE_NOTE)
    else:
        preset, not_preset = _preset_of(fid)
        name = f"the trade study {trade_study_file}" if trade_study_file else "the trade study"
        comp, reason = fidelity_component(trade_study, material.sha256, preset,
                                          rate_deg_per_s, not_preset, source=name,
                                          fidelity=fid.todict())
        if comp is None:
            notes.append(f"The trade study was not used (the fidelity's error is not "
                         f"counted): {reason}.")
        else:
            components.append(comp)
    components_box, notes_box = geometry_context(material, fid)
    components += components_box
    notes += notes_box
    keys = [u.key for u in material.uncertainties]
    if keys and not sensitivity:
        notes.append(_no_sensitivity_note(keys))
    if sensitivity and not keys:
        notes.append("--sensitivity: the material file states no input uncertainty (a "
                     "contact value as {value, std} or {value, range}); nothing was varied.")
    return components, notes


def geometry_context(material, fid):
    """(components, notes) of the tilting box's length and dimension at fidelity ``fid``:
    see :func:`box_geometry_context`."""
    d = material.diameter_m
    return box_geometry_context(fid.box_scale_for(d) * BOX_LENGTH_M / d, BOX_LENGTH_M / d,
                                fid.dimension, fid.depth_d, fid.side_walls)


def box_geometry_context(length_d, code_length_d, dimension, depth_d=0.0, side_walls=False):
    """(components, notes) of a tilting box ``length_d`` mean diameters long (the Code's
    box is ``code_length_d`` of them) in ``dimension`` 2 or 3 (a slab ``depth_d`` deep, or
    with ``side_walls``): for a 2D box its measured bias against the longest box measured
    (:func:`imsbc_tool.analysis.box_size.box_component`) and against a 3D slab
    (:func:`imsbc_tool.analysis.dimension.dimension_component`), and what of them is not
    counted."""
    comps, notes = [], []
    if dimension == 3:
        notes.append(f"The box-size bias was measured in 2D and is not counted for this 3D "
                     f"box ({length_d:.0f} d long).")
    else:
        comp, reason = box_component(length_d, code_length_d)
        if comp is not None:
            comps.append(comp)
        else:
            notes.append(f"The box's length is not counted: {reason}.")
        rest = box_note(length_d, code_length_d)
        notes += [rest] if rest else []
    comp, reason = dimension_component(dimension, depth_d, side_walls)
    if comp is not None:
        comps.append(comp)
    elif dimension == 2:
        notes.append(f"The dimension is not counted: {reason}.")
    notes.append(dimension_note(dimension, depth_d, side_walls))
    return comps, notes


def _tilt_job(material, fid, sensitivity, rate_deg_per_s, executor, checkpoints, **kwargs):
    """The tilt's fillings and then, with ``sensitivity``, the paired fillings at each
    stated input -+ its uncertainty on the same seeds: (TiltResult, (inputs, components,
    interrupted) or None)."""
    tilt = tilting_box(material, fid, rate_deg_per_s=rate_deg_per_s, executor=executor,
                       checkpoints=checkpoints, **kwargs)
    if not (sensitivity and material.uncertainties and tilt.angle_of_repose_deg is not None
            and not tilt.interrupted):
        return tilt, None
    seeds = [f.seed for f in tilt.fillings]
    return tilt, input_sensitivity(material, fid, rate_deg_per_s, seeds, executor,
                                   checkpoints)


def _record(name, value, runtime_s, results, out, keep_frames, beam_m, context=((), ())):
    """Put one finished test's value into the results dictionary and the outputs; returns
    whether it was interrupted (a tilt with only some fillings, or its sensitivity runs).
    ``context``: the tilt's (components, notes) of :func:`uncertainty_context`."""
    code = results["material"]["code"]
    if name != "tilt":
        section, axis_traces = value
        results[name] = {**section, "runtime_s": runtime_s}
        out.traces.update(axis_traces)
        return False
    value, sens = value
    components, notes = list(context[0]), list(context[1])
    inputs, sens_interrupted = None, False
    if sens is not None:
        inputs, found, sens_interrupted = sens
        components += found
        if sens_interrupted:
            notes.append("The sensitivity runs were interrupted: the inputs not measured "
                         "are not counted; run the same command with --resume.")
    results["tilt"] = {**tilt_section(value, beam_m, code, components, notes, inputs),
                       "runtime_s": runtime_s}
    for f in value.fillings:
        out.traces[f"tilt_filling_{f.seed}"] = f.trace
        out.snapshots[f"tilt_snapshots_{f.seed}"] = f.snapshots
        if keep_frames:
            out.frames[f.seed] = f.frames
    return value.interrupted or sens_interrupted


def material_section(material):
    """The results dictionary's material section: what the report shows of ``material``."""
    cargo = material.cargo
    return {"name": material.name, "file": material.path, "sha256": material.sha256,
            "cohesive": bool(cargo.cohesive) if cargo else False,
            "group": cargo.group if cargo else None,
            "code": cargo.code if cargo else "imsbc",
            "imsbc_name": cargo.imsbc_name if cargo else None,
            "diameter_mm": material.diameter_m * 1e3,
            "schedule_angle_of_repose_deg": (
                list(cargo.schedule_angle_of_repose_deg)
                if cargo and cargo.schedule_angle_of_repose_deg else None),
            "tangential": material.tangential, "friction": material.friction,
            "rolling_friction": material.rolling_friction,
            "diameter_rel_std": material.diameter_rel_std,
            "max_diameter_mm": material.sizes.max_diameter_m * 1e3,
            # a graded cargo's sieve analysis (diameter_mm, passing_percent)
            "size_distribution": (material.size_distribution.todict()
                                  if material.size_distribution else None),
            "density_kg_per_m3": material.density_kg_per_m3,
            "young_modulus_pa": material.young_modulus_pa,
            "poisson_ratio": material.poisson_ratio,
            "restitution": material.restitution,
            "restitution_speed_m_per_s": material.restitution_speed_m_per_s,
            "shear_damping_n_s_per_m": material.shear_damping_n_s_per_m,
            "schedule_angle_not_applicable": bool(
                cargo and cargo.schedule_angle_not_applicable),
            "liable_to_liquefy": bool(cargo and cargo.group in GROUPS_LIABLE_TO_LIQUEFY),
            "sources": list(material.sources),
            "estimates": list(material.estimates),
            "calibration": material.calibration,
            "uncertainties": [u.todict() for u in material.uncertainties],
            **{key: getattr(cargo, key, None) for key in (
                "bulk_density_kg_per_m3", "stowage_factor_m3_per_t",
                "moisture_content_percent", "tml_percent")}}


def assess(material, tests=AVAILABLE_TESTS, fidelity="standard",
           rate_deg_per_s=TILT_RATE_DEG_PER_S,
           fillings=None, beam_m=None, seed=0, jobs=None, executor=None, progress=None,
           amplitude_m=0.10, fill_fraction=0.5, keep_frames=False, checkpoints=None,
           ci_deg=CI_DEG, max_fillings=MAX_FILLINGS, job=None, trade_study=None,
           trade_study_file=None, sensitivity=False):
    """Run the named tests; returns (results dict, :class:`Outputs`). ``fidelity``: a
    preset name or a :class:`Fidelity`; ``fillings``: a number or ``"auto"`` (until the
    band is decided, the half-width is below ``ci_deg`` [deg] or ``max_fillings`` ran; see
    :func:`.tilting_box.tilting_box`); ``checkpoints``: a
    :class:`imsbc_tool.storage.Checkpoints` that keeps every finished filling and shaking
    run (and, resuming, reads them back); ``job``: who ran it for whom (client, vessel,
    sample, analyst, notes: strings), for the report's header. A cargo whose declared
    moisture content is at or above its TML is not assessed (ValueError with the Code's
    reason).

    The tilt's complete uncertainty (``results["tilt"]["uncertainty"]``,
    :mod:`imsbc_tool.analysis.uncertainty`) counts the fillings' spread and, when given,
    the fidelity's error measured by ``trade_study`` (a trade.json dictionary of the same
    material file, read from ``trade_study_file``) and, with ``sensitivity``, the angle's
    response to each input uncertainty the material file states (2 more tilts of the same
    seeds per input: :mod:`.sensitivity`)."""
    t0 = time.perf_counter()
    fid = fidelity if isinstance(fidelity, Fidelity) else get_preset(fidelity)
    shaking = [t for t in tests if t in SHAKING_TESTS]
    if shaking:
        check_tank(material, fid, shaking)   # fails here, once, before any run
    if ("sway" in tests or "heave" in tests) and not 0.05 <= fill_fraction <= 0.95:
        raise ValueError(f"fill_fraction = {fill_fraction!r}: must be within 0.05..0.95")
    if sensitivity and "tilt" in tests and material.uncertainties:
        n_fill = fid.fillings if fillings is None else fillings
        if n_fill != "auto" and int(n_fill) < 2:
            raise ValueError(f"fillings = {n_fill!r} with sensitivity (--sensitivity): the "
                             "slope's standard error needs at least 2 paired fillings; ask "
                             "for --fillings 2 or more")
    cargo = material.cargo
    stop = moisture_gate(cargo.moisture_content_percent, cargo.tml_percent) if cargo else None
    if stop:
        raise ValueError(f"{material.path}: {stop}")
    results = {
        "schema": RESULTS_SCHEMA, "tool_version": __version__, "seed": int(seed),
        "tests": list(tests), "provenance": provenance(),
        "material": material_section(material),
        "job": dict(job or {}),
        "fidelity": {"preset": fid.name, **{k: v for k, v in fid.todict().items()
                                            if k != "name"}},
    }
    check = head_on_collision(material, material.restitution_speed_m_per_s)
    results["contact_check"] = check.todict()
    out = Outputs()
    # One process pool for every test: the tilt's fillings (the longest tasks, submitted
    # first) and the two frequency searches run side by side, each driven from a thread,
    # so no core waits for the last filling or the slowest frequency of a round.
    workers = jobs or os.cpu_count() or 1
    own = executor is None
    pool = process_pool(workers) if own else executor
    workers_of_pool = worker_processes(pool) if own else []
    drivers = ThreadPoolExecutor(max_workers=3, thread_name_prefix="assess")
    jobs_by_test = {}
    context = (uncertainty_context(material, fid, rate_deg_per_s, trade_study,
                                   trade_study_file, sensitivity)
               if "tilt" in tests else ((), ()))
    if "tilt" in tests:
        # the Code's size limit applies to the largest particles: mean + 3 sigma, or a
        # graded cargo's first sieve that passes everything
        d_max_mm = results["material"]["max_diameter_mm"]
        in_scope, reason = tilting_box_scope(d_max_mm, results["material"]["cohesive"])
        if not in_scope:
            m = results["material"]
            if d_max_mm >= TILT_MAX_PARTICLE_SIZE_MM and d_max_mm != m["diameter_mm"]:
                reason += (f" The size is that of the largest particles, "
                           f"{d_max_mm:.3g} mm: " + (
                               "the sieve analysis's first sieve that passes everything"
                               if m.get("size_distribution") else
                               f"the mean {m['diameter_mm']:.3g} mm plus 3 standard "
                               f"deviations ({m['diameter_rel_std']:g} of the mean)") + ".")
            results["tilt"] = {"in_scope": False, "reason": reason}
        else:
            # the components known before the fillings: with --fillings auto, the
            # fillings stop once they no longer limit the combined interval
            others = [c.std_deg for c in context[0]]
            jobs_by_test["tilt"] = drivers.submit(
                _timed, _tilt_job, material, fid, sensitivity, rate_deg_per_s=rate_deg_per_s,
                fillings=fillings, seed=seed, executor=pool, jobs=workers, progress=progress,
                ci_deg=ci_deg, max_fillings=max_fillings,
                other_std_deg=math.sqrt(sum(u * u for u in others)) if others else None,
                keep_frames=keep_frames, checkpoints=checkpoints)
    # Each search bisects (one point per round): it needs the fewest runs to a tolerance,
    # the searches and the tilt keep the workers busy side by side, and the points
    # evaluated do not depend on --jobs (same input and seed, same numbers on any machine).
    fills = SharedFills()          # the two searches' identical bed, filled once
    for axis in ("sway", "heave"):
        if axis in tests:
            jobs_by_test[axis] = drivers.submit(_timed, _shaking, material, fid, axis,
                                                amplitude_m, fill_fraction, seed, pool,
                                                SEARCH_POINTS_PER_ROUND, checkpoints, fills)
    interrupted = aborted = False
    pending = dict(jobs_by_test)
    try:
        while pending and not interrupted:
            name, job = next(iter(pending.items()))
            value = job.result()
            del pending[name]
            interrupted = _record(name, *value, results, out, keep_frames, beam_m, context)
    except LOST as exc:
        interrupted = True
        if isinstance(exc, BrokenExecutor):
            results["interrupted_reason"] = WORKER_LOST_MESSAGE
    except BaseException:
        aborted = True            # bad input or a bug in one test: stop the others at once
        raise
    finally:
        if (aborted or interrupted) and own:
            pool.shutdown(wait=False, cancel_futures=True)
        if aborted and own:
            stop_workers(workers_of_pool)   # the other drivers' tasks then end at once
        if interrupted:
            # keep every test that finished, and the tilt's finished fillings (its driver
            # returns them once the rest are cancelled)
            for name, job in pending.items():
                try:
                    value = job.result(timeout=INTERRUPT_WAIT_S)
                except BaseException:  # noqa: BLE001 - cancelled or interrupted: lost
                    continue
                _record(name, *value, results, out, keep_frames, beam_m, context)
        if own and (interrupted or failures(results)):
            # an interrupted task's filling, or the other runs of a failed search's batch,
            # are still in the workers, and nobody waits for them any more
            stop_workers(workers_of_pool)
        drivers.shutdown(wait=True, cancel_futures=True)
        if own:
            pool.shutdown(wait=True, cancel_futures=True)
    results["interrupted"] = interrupted or bool((results.get("tilt") or {}).get("interrupted"))
    results["failures"] = failures(results)
    tilt_deg = (results.get("tilt") or {}).get("angle_of_repose_deg")
    sway = results.get("sway")
    if sway and sway.get("in_scope") and tilt_deg is not None:
        tan_tilt = math.tan(math.radians(tilt_deg))
        sway["tan_tilt_angle"] = tan_tilt
        # the pseudo-static anchor: the frequency at which Gamma = tan(angle of repose)
        sway["anchor_frequency_hz"] = frequency_for_gamma(amplitude_m, tan_tilt)
        sway["critical_gamma_over_tan_tilt"] = (
            None if sway["critical_frequency_hz"] is None else sway["critical_gamma"] / tan_tilt)
    # the contacts the numbers came from: the tilt's, else the softest shaking run's
    shaken = [s["stiffness_scale_range"][0] for s in (results.get(a) or {} for a in SHAKING_TESTS)
              if s.get("stiffness_scale_range")]
    tilt_scale = (results.get("tilt") or {}).get("stiffness_scale",
                                                 min(shaken) if shaken else 1.0)
    results["restitution_curve"] = restitution_curve(material, tilt_scale)
    results["runtime_s"] = time.perf_counter() - t0
    return results, out
