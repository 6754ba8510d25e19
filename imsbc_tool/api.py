"""The Python API: the assessment and the trade study as functions that return objects, for
a notebook or a script. The command line (``assess``, ``imsbc-tool trade``) parses its flags,
calls these and hands the result to :mod:`imsbc_tool.report`; it computes nothing else.

Example (a quick tilting-box screening of the bundled glass beads, two fillings)::

    import imsbc_tool

    a = imsbc_tool.assess("materials/glass_beads.yaml", tests=["tilt"], fidelity="quick",
                          fillings=2)
    print(a.angle_of_repose_deg, a.ci95_deg, a.band)
    a.fillings                      # pandas DataFrame: one row per filling
    a.traces["tilt_filling_0"]      # DataFrame: time_s, angle_deg, com_x_m, ...
    a.save("out/glass_beads")       # results.json, CSV, figures and index.html
    b = imsbc_tool.load("out/glass_beads")   # the same numbers, read back

Units are SI inside; names at the edges carry theirs (``rate_deg_per_s``, ``beam_m``).
"""
from pathlib import Path

import numpy as np
import pandas as pd

from .analysis.stopping import CI_DEG, MAX_FILLINGS
from .experiments import assessment as _assessment
from .experiments.assessment import AVAILABLE_TESTS, Outputs
from .material import Material, load_material
from .regulation.constants import TILT_RATE_DEG_PER_S
from .storage import Checkpoints, read_json

CHECKPOINT_FOLDER = ".checkpoint"     # inside an assessment's output folder


def _material(material):
    return material if isinstance(material, Material) else load_material(material)


class Assessment:
    """One material's assessment: ``results`` (the dictionary results.json holds) and what
    was computed beside it (``outputs``: traces, snapshots, frames). Built by
    :func:`assess` or read back by :func:`load`; every number is in ``results``, and the
    properties below are views of it."""

    def __init__(self, results, outputs=None, checkpoints=None):
        self.results = results
        self.outputs = outputs or Outputs()
        self._checkpoints = checkpoints

    def __repr__(self):
        angle = self.angle_of_repose_deg
        text = "no angle" if angle is None else f"angle of repose {angle:.1f} deg"
        return f"<Assessment of {self.material_name}: {text}, band {self.band}>"

    # --- numbers ----------------------------------------------------------------------
    @property
    def material_name(self):
        return self.results["material"]["name"]

    @property
    def tilt(self):
        """The tilt section of results.json, or {} when the tilt did not run."""
        return self.results.get("tilt") or {}

    @property
    def angle_of_repose_deg(self):
        """Mean onset angle of the fillings that finished [deg], or None."""
        return self.tilt.get("angle_of_repose_deg")

    @property
    def std_deg(self):
        return self.tilt.get("std_deg")

    @property
    def ci95_deg(self):
        """Student-t 95 % interval of the mean onset angle [deg], or None."""
        ci = self.tilt.get("ci95_deg")
        return None if ci is None else tuple(ci)

    @property
    def classification(self):
        return self.tilt.get("classification")

    @property
    def band(self):
        """The IMSBC angle-of-repose band ('le30', '30to35', 'gt35'), or None."""
        return (self.classification or {}).get("band")

    @property
    def borderline(self):
        return bool((self.classification or {}).get("borderline"))

    @property
    def uncertainty(self):
        """The complete uncertainty of the angle (results.json's ``tilt.uncertainty``:
        components, combined ``ci95_deg``, ``band_withheld``, notes), or None."""
        return self.tilt.get("uncertainty")

    @property
    def band_withheld(self):
        """True when the combined interval spans two bands: no band is stated."""
        return bool((self.uncertainty or {}).get("band_withheld"))

    def critical_frequency_hz(self, axis):
        """The critical frequency of 'sway' or 'heave' [Hz], or None."""
        return (self.results.get(axis) or {}).get("critical_frequency_hz")

    @property
    def interrupted(self):
        return bool(self.results.get("interrupted"))

    @property
    def failures(self):
        """Every task that failed numerically: [{"test", "seed", "error", "kind"}]."""
        return list(self.results.get("failures", []))

    # --- tables -----------------------------------------------------------------------
    @property
    def fillings(self):
        """One row per tilt filling (finished and failed): seed, status, onset_angle_deg,
        residual_angle_deg, particles, removed_particles, runtime_s, dt_s, error."""
        rows = [{"seed": f["seed"], "status": "finished", "onset_angle_deg": f["onset_angle_deg"],
                 "residual_angle_deg": f["residual_angle_deg"], "particles": f["particles"],
                 "removed_particles": f["removed_particles"], "runtime_s": f["runtime_s"],
                 "dt_s": f["dt_s"], "error": None} for f in self.tilt.get("fillings", [])]
        rows += [{"seed": f["seed"], "status": "failed", "error": f["error"]}
                 for f in self.tilt.get("failed_fillings", [])]
        columns = ["seed", "status", "onset_angle_deg", "residual_angle_deg", "particles",
                   "removed_particles", "runtime_s", "dt_s", "error"]
        return pd.DataFrame(rows, columns=columns).sort_values("seed", ignore_index=True)

    @property
    def sweeps(self):
        """Every shaking run of both searches: axis, frequency_hz, response_d (horizontal),
        response_vertical_d [d], runtime_s."""
        rows = [{"axis": axis, **point} for axis in ("sway", "heave")
                for point in (self.results.get(axis) or {}).get("sweep", [])]
        return pd.DataFrame(rows, columns=["axis", "frequency_hz", "response_d",
                                           "response_vertical_d", "runtime_s"])

    @property
    def traces(self):
        """name -> DataFrame: ``tilt_filling_<seed>`` (time_s, angle_deg, com_x_m, com_y_m,
        particles, downslope_d) and ``<axis>_<f>hz`` (time_s, com_x_m, com_y_m)."""
        return {name: pd.DataFrame({k: np.asarray(v) for k, v in columns.items()})
                for name, columns in self.outputs.traces.items()}

    # --- files ------------------------------------------------------------------------
    def save(self, folder, vtk_dir=None, animate=False):
        """Write the assessment into ``folder`` (results.json, the traces as CSV, the
        snapshots, the figures and index.html; ``vtk_dir``: also the tilt's particles as
        VTK, ``animate``: a GIF of each filling, both needing ``keep_frames``); then, for a
        complete run, remove the checkpoints it kept. Returns the report's path."""
        from .report import write_assessment
        page = write_assessment(self, Path(folder), vtk_dir=vtk_dir, animate=animate)
        if self._checkpoints is not None and not self.interrupted:
            self._checkpoints.clear()           # complete and saved: nothing left to resume
        return page


def assess(material, tests=AVAILABLE_TESTS, fidelity="standard", *,
           rate_deg_per_s=TILT_RATE_DEG_PER_S, fillings=None, beam_m=None, seed=0, jobs=None,
           executor=None, amplitude_m=0.10, fill_fraction=0.5, keep_frames=False,
           checkpoint_dir=None, resume=False, progress=None, ci_deg=CI_DEG,
           max_fillings=MAX_FILLINGS, job=None, trade_study=None, sensitivity=False):
    """Assess a material (a path to its YAML file, or a :class:`~imsbc_tool.material.Material`)
    with the virtual IMSBC tilting box and the sway and heave critical-frequency searches.

    tests: any of 'tilt', 'sway', 'heave'; fidelity: 'quick', 'standard', 'reference' or
    a :class:`~imsbc_tool.fidelity.Fidelity`; rate_deg_per_s: the tilt rate [deg/s] (the
    Code's 0.3 by default); fillings: independent fillings of the box (default: the
    preset's), or ``"auto"``: fillings in rounds of one per worker until the sequential
    95 % interval of the mean lies in one IMSBC band, or its half-width is below
    ``ci_deg`` [deg], or ``max_fillings`` ran (``results["tilt"]["stopped_by"]`` says
    which; the interval's coverage is measured in :mod:`imsbc_tool.analysis.stopping`);
    beam_m: the ship's beam [m] for the numeric dh limit; seed: the first
    filling's seed (same input and seed, same numbers); jobs: worker processes (default:
    one per core) unless ``executor`` (any ``concurrent.futures.Executor``) is given;
    amplitude_m [m] and fill_fraction [-]: the shaking tank's motion and bed; keep_frames:
    keep every capture of the tilt (for VTK export and animation); checkpoint_dir: keep
    every finished task there (and, with ``resume``, read them back), so an interrupted run
    continues; progress: ``progress(done, total)`` after each tilt filling; job: who ran
    the assessment for whom ({"client", "vessel", "sample", "analyst", "notes"}: strings),
    printed in the report's header (:func:`load_job` reads it from a YAML file).

    The complete uncertainty of the angle (``Assessment.uncertainty``, results.json's
    ``tilt.uncertainty``) combines the fillings' spread with, when given, trade_study: the
    path of a trade.json (or its dictionary) of the same material file, whose row of this
    preset against its reference is the fidelity's error (refused, with the reason in the
    notes, for another version of the file, a study without the tilt, or the reference
    preset itself), and, with sensitivity=True, the angle's response to each input
    uncertainty the material file states (``friction: {value: 0.3, std: 0.03}``), measured
    by 2 more tilts of the same seeds per input.

    Returns an :class:`Assessment`. Raises MaterialError or ValueError for bad input; a
    task that fails numerically is reported in ``Assessment.failures`` beside the others.

    >>> a = assess("materials/glass_beads.yaml", tests=["tilt"], fidelity="quick",
    ...            fillings=2)                                   # doctest: +SKIP
    >>> a.fillings[["seed", "onset_angle_deg"]]                  # doctest: +SKIP
    """
    unknown = [t for t in tests if t not in AVAILABLE_TESTS]
    if not tests or unknown:
        raise ValueError(f"tests {list(tests)!r}: unknown {unknown or '(none given)'}; "
                         f"available: {', '.join(AVAILABLE_TESTS)}")
    checkpoints = (None if checkpoint_dir is None
                   else Checkpoints(str(checkpoint_dir), resume=resume))
    study_file = None
    if trade_study is not None and not isinstance(trade_study, dict):
        from .experiments.trade import read_trade_study
        study_file, trade_study = str(trade_study), read_trade_study(trade_study)
    results, outputs = _assessment.assess(
        _material(material), tests=tuple(tests), fidelity=fidelity,
        rate_deg_per_s=rate_deg_per_s, fillings=fillings, beam_m=beam_m, seed=seed,
        jobs=jobs, executor=executor, progress=progress, amplitude_m=amplitude_m,
        fill_fraction=fill_fraction, keep_frames=keep_frames, checkpoints=checkpoints,
        ci_deg=ci_deg, max_fillings=max_fillings, job=job, trade_study=trade_study,
        trade_study_file=study_file, sensitivity=sensitivity)
    return Assessment(results, outputs, checkpoints)


JOB_KEYS = ("client", "vessel", "sample", "analyst", "notes")


def load_job(path=None, **fields):
    """The report header's job fields: from a small YAML file (keys JOB_KEYS, strings) and
    then ``fields`` (None values ignored) on top; ValueError naming the file, the key and
    what is allowed."""
    from ._strict_yaml import Checker, read_yaml
    job = {}
    if path is not None:
        doc, _ = read_yaml(Path(path), ValueError, "job")
        chk = Checker(str(path), ValueError)
        doc = chk.mapping("top level", doc, JOB_KEYS, ())
        job = {k: chk.string(k, v) for k, v in doc.items()}
    job.update({k: v for k, v in fields.items() if v is not None})
    unknown = sorted(set(job) - set(JOB_KEYS))
    if unknown:
        raise ValueError(f"job fields {unknown}: must be among {', '.join(JOB_KEYS)}")
    return job


def load(folder):
    """Read a saved assessment back from ``folder`` (what :meth:`Assessment.save` or the
    ``assess`` command wrote): results.json, the CSV traces and the snapshots.

    >>> b = load("reports/glass_beads")                        # doctest: +SKIP
    >>> b.angle_of_repose_deg, b.band                            # doctest: +SKIP
    """
    folder = Path(folder)
    results = read_json(folder / "results.json")
    if not isinstance(results, dict) or "material" not in results:
        raise ValueError(f"{folder}: no readable results.json of an assessment there")
    outputs = Outputs()
    for path in sorted(folder.glob("*.csv")):
        frame = pd.read_csv(path)
        outputs.traces[path.stem] = {name: frame[name].to_numpy() for name in frame.columns}
    for path in sorted(folder.glob("tilt_snapshots_*.npz")):
        with np.load(path) as data:
            outputs.snapshots[path.stem] = {name: data[name] for name in data.files}
    return Assessment(results, outputs)


class Trade:
    """A speed-against-accuracy study: ``results`` (the dictionary trade.json holds) with
    every row's runtime, numbers and differences from the reference run."""

    def __init__(self, results):
        self.results = results

    def __repr__(self):
        return (f"<Trade of {self.results['material']['name']}: {len(self.results['rows'])} "
                f"rows against {self.results['reference']['label']}>")

    @property
    def rows(self):
        """One row per variant: label, runtime_s, speedup, angle_of_repose_deg,
        error_angle_deg (+- error_angle_se_deg), the critical frequencies and their
        relative errors, as a DataFrame."""
        return pd.DataFrame(self.results["rows"])

    @property
    def reference(self):
        return self.results["reference"]

    @property
    def interrupted(self):
        return bool(self.results.get("interrupted"))

    @property
    def failures(self):
        """[(row label, failure)] of every task that failed numerically."""
        return [(r["label"], f) for r in self.results["rows"] for f in r.get("failures", [])]

    def save(self, folder):
        """Write trade.json, trade.html and its figure into ``folder``; returns the page."""
        from .report import render_trade
        from .report.files import write_results
        write_results(Path(folder) / "trade.json", self.results)
        return render_trade(self.results, Path(folder))


def _variant(spec, base):
    from .experiments.trade import Variant, knob_variant, preset_variant
    if isinstance(spec, Variant):
        return spec
    if isinstance(spec, str):
        return preset_variant(spec)
    knob, value = spec
    return knob_variant(knob, value, base)


def trade(material, presets=None, vary=None, reference=None, *, base="standard",
          tests=AVAILABLE_TESTS, rate_deg_per_s=TILT_RATE_DEG_PER_S, fillings=None, seed=0,
          jobs=None, folder=None, resume=False, log=None, executor=None):
    """Runtime against error: the assessment of ``material`` at each preset in ``presets``
    (names, or rows prepared with :func:`experiments.trade.knob_variant`) and at each value
    of each knob in ``vary`` ({knob: [values]}, applied to the preset ``base``), every number compared with the ``reference`` run (a preset name or a
    (knob, value) pair; default: the 'reference' preset when presets are given, else the
    last value of the last knob). Each row's results.json is kept under ``folder``/rows
    (default reports/trade/<material file stem>), and ``resume`` reuses the rows and the
    tasks already there. ``log(text)`` is told which row runs. Returns a :class:`Trade`.

    >>> t = trade("materials/glass_beads.yaml", presets=["quick", "standard"],
    ...           reference="standard", tests=["tilt"], fillings=2)   # doctest: +SKIP
    >>> t.rows[["label", "runtime_s", "error_angle_deg"]]                # doctest: +SKIP
    """
    from .experiments.trade import trade_study
    mat = _material(material)
    rows = [_variant(p, base) for p in presets or ()]
    rows += [_variant((knob, v), base) for knob, values in (vary or {}).items()
             for v in values]
    if not rows:
        raise ValueError("a trade study needs at least one preset or knob value")
    if reference is None:
        reference = "reference" if presets else rows[-1]
    folder = Path(folder) if folder else Path("reports") / "trade" / Path(mat.path).stem
    return Trade(trade_study(mat, rows, _variant(reference, base), tests=tuple(tests),
                             rate_deg_per_s=rate_deg_per_s, fillings=fillings, seed=seed,
                             jobs=jobs, folder=folder, resume=resume, log=log,
                             executor=executor))


class Calibration:
    """A calibration against a measured angle: ``results`` (the dictionary
    calibration.json holds: knob, value, ci95, target_angle_deg, points, fit, ...)."""

    def __init__(self, results, material_path, checkpoints=None):
        self.results = results
        self.material_path = material_path
        self._checkpoints = checkpoints

    def __repr__(self):
        r = self.results
        value = "no value" if r.get("value") is None else f"{r['knob']} = {r['value']:.3g}"
        return f"<Calibration of {r['material']['name']} to {r['target_angle_deg']:g} deg: {value}>"

    @property
    def value(self):
        return self.results.get("value")

    @property
    def ci95(self):
        ci = self.results.get("ci95")
        return None if ci is None else tuple(ci)

    @property
    def status(self):
        return self.results.get("status")

    @property
    def points(self):
        """Every filling: knob_value, seed, onset_angle_deg, runtime_s, error."""
        return pd.DataFrame(self.results["points"])

    def save(self, folder):
        """Write calibration.json, the calibrated material file (when a value was found),
        the figure and index.html; returns (index.html, calibrated file or None)."""
        from .report.calibration import write_calibration
        written = write_calibration(self.results, self.material_path, Path(folder))
        if self._checkpoints is not None and not self.results.get("interrupted"):
            self._checkpoints.clear()           # complete and saved: nothing left to resume
        return written


def calibrate(material, angle_deg, *, angle_std_deg=0.0, knob="contact.friction",
              knob_range=None, knob2=None, knob2_range=None, fidelity="quick",
              rate_deg_per_s=TILT_RATE_DEG_PER_S, fillings=None, budget_fillings=None,
              seed=0, jobs=None, executor=None, checkpoint_dir=None, resume=False,
              progress=None, measured_source=None):
    """The value of ``knob`` ('contact.friction' or 'contact.rolling_friction') at which
    the virtual tilting box of ``material`` (a path to its file) gives the measured
    ``angle_deg`` [deg] with standard uncertainty ``angle_std_deg`` [deg], within
    ``knob_range`` (lo, hi); ``knob2``: a second knob whose range is mapped (the pairs that
    reach the angle). ``fillings``: fillings at each starting knob value; at most
    ``budget_fillings`` in all. Returns a :class:`Calibration`.

    >>> c = calibrate("materials/glass_beads.yaml", 20.0, angle_std_deg=1.0,
    ...               fidelity="quick")                          # doctest: +SKIP
    >>> c.value, c.ci95; c.save("out/glass_calibration")       # doctest: +SKIP
    """
    import datetime

    from . import __version__
    from .experiments import calibration as cal
    from .fidelity import Fidelity, get_preset
    mat = _material(material)
    fid = fidelity if isinstance(fidelity, Fidelity) else get_preset(fidelity)
    checkpoints = (None if checkpoint_dir is None
                   else Checkpoints(str(checkpoint_dir), resume=resume))
    result = cal.calibrate(
        mat, knob, angle_deg, target_std_deg=angle_std_deg, knob_range=knob_range,
        fidelity=fid, rate_deg_per_s=rate_deg_per_s,
        fillings_per_value=fillings or cal.FILLINGS_PER_VALUE,
        budget_fillings=budget_fillings or cal.BUDGET_FILLINGS, seed=seed, jobs=jobs,
        executor=executor, checkpoints=checkpoints, progress=progress, knob2=knob2,
        knob2_range=knob2_range)
    results = result.todict()
    held = {k: getattr(mat, name) for k, (name, _, _) in cal.KNOBS.items()
            if k not in (knob, knob2)}
    results.update(
        material={"name": mat.name, "file": mat.path, "sha256": mat.sha256},
        tool_version=__version__, held=held, measured_source=measured_source,
        date_utc=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        disagreeing=(results.get("inversion") or {}).get("disagreeing", []))
    return Calibration(results, mat.path, checkpoints)


class Shift:
    """A cargo-shift assessment's results (``results``: the dictionary written as
    results.json; ``results["shift"]`` holds the numbers), with the traces and snapshots
    that :meth:`save` writes beside it."""

    def __init__(self, results, traces=None, snapshots=None, ship=None, checks=None,
                 checkpoints=None):
        self.results, self.traces, self.snapshots = results, traces or {}, snapshots or {}
        self._ship, self._checks, self._checkpoints = ship, checks, checkpoints

    def __repr__(self):
        s = self.results["shift"]
        return (f"<Shift of {self.results['material']['name']} in {self.results['hold']['name']}: "
                f"permanent shift {s['permanent_shift_d']:+.2f} d, simulated / assumed "
                f"moment {s['grain_code']['ratio']:.3g}>")

    @property
    def permanent_shift_d(self):
        """Mean transverse permanent shift [mean grain diameters], + to starboard."""
        return self.results["shift"]["permanent_shift_d"]

    @property
    def ratio(self):
        """Simulated / the Grain Code's assumed heeling moment [-]."""
        return self.results["shift"]["grain_code"]["ratio"]

    def save(self, folder):
        """results.json, the traces as CSV, the figures and index.html in ``folder``, then
        the checkpoints it kept are removed (the run is complete); returns the report's
        path."""
        from .report.shift import write_shift
        page = write_shift(self.results, self.traces, self.snapshots, Path(folder),
                           ship=self._ship, checks=self._checks)
        if self._checkpoints is not None:
            self._checkpoints.clear()
        return page


def ship_motion(roll_deg=None, roll_period_s=None, *, cycles=10.0, ramp_cycles=None,
                sway_m=None, heave_m=None, motion_csv=None, hold=None):
    """The ship motion of the ``shift`` command: a roll of ``roll_deg`` [deg] and period
    ``roll_period_s`` [s] (``cycles`` periods, ramped in and out over ``ramp_cycles``,
    default 2 periods, or a quarter of the cycles when there are fewer than 8),
    with a sway and/or heave of the roll axis of ``sway_m`` / ``heave_m`` [m] amplitude
    at the roll's period; or a recorded motion from ``motion_csv`` (checked against
    ``hold``, a :class:`~imsbc_tool.holds.Hold`)."""
    from .scenes import motions
    if motion_csv is not None:
        if roll_deg is not None or sway_m is not None or heave_m is not None:
            raise ValueError("give either a recorded motion (--motion) or a regular one "
                             "(--roll-deg/--roll-period-s, --sway-m, --heave-m), not both")
        return motions.load_motion_csv(motion_csv, hold=hold)
    if roll_deg is None or roll_period_s is None:
        raise ValueError("a motion needs --roll-deg A and --roll-period-s T (or --motion "
                         "MOTION.csv)")
    if ramp_cycles is None:
        ramp_cycles = min(2.0, cycles / 4.0)
    parts = [motions.Roll(amplitude_deg=roll_deg, period_s=roll_period_s, cycles=cycles,
                          ramp_cycles=ramp_cycles)]
    for axis, amplitude in (("sway", sway_m), ("heave", heave_m)):
        if amplitude is not None:
            parts.append(motions.Translation(axis=axis, amplitude_m=amplitude,
                                             period_s=roll_period_s, cycles=cycles,
                                             ramp_cycles=ramp_cycles))
    return parts[0] if len(parts) == 1 else motions.Combined(tuple(parts))


def shift(material, hold, motion, fill="filled", fidelity="standard", *, fillings=3, seed=0,
          jobs=None, executor=None, search=None, progress=None, ship=None, waves=None,
          checkpoint_dir=None, resume=False, threshold_d=1.0, scale=None):
    """Cargo shift in a hold: ``fillings`` fillings of ``hold`` (a path to a hold file or a
    :class:`~imsbc_tool.holds.Hold`) with ``material`` to ``fill`` ('filled' or a fill
    height [m above the inner bottom]), each moved by ``motion`` (:func:`ship_motion`);
    ``search='roll-amplitude'``: also the smallest roll amplitude [deg] that shifts the
    cargo ``threshold_d`` grain diameters (default 1); ``ship`` (a path to a ship file or a
    :class:`~imsbc_tool.ships.Ship`): also the Grain Code's intact stability check for the
    simulated and the assumed moment (``results["shift"]["stability"]``); ``waves`` (a
    :class:`~imsbc_tool.ship_roll.BeamWaves`, with ``ship``): the ship's own roll in
    regular beam waves integrated with the cargo, the cargo's moment fed back every 40th
    of the wave period (``motion`` may then be None; ``results["shift"]["coupled"]``);
    ``checkpoint_dir``: keep every finished filling there (and, with ``resume``, read them
    back), so an interrupted run continues; ``scale``: the model's length scale (model /
    ship; default the seed tank's 192 mm breadth over the hold's). Returns a
    :class:`Shift`.

    >>> m = ship_motion(roll_deg=20, roll_period_s=14)                # doctest: +SKIP
    >>> s = shift("materials/wheat.yaml", "holds/panamax.yaml", m, fill=12.0)  # doctest: +SKIP
    >>> s.permanent_shift_d, s.ratio                                  # doctest: +SKIP
    """
    from .experiments.shift import shift_study
    from .holds import Hold, load_hold
    from .ships import Ship, load_ship
    hold = hold if isinstance(hold, Hold) else load_hold(hold)
    if ship is not None and not isinstance(ship, Ship):
        ship = load_ship(ship)
    checkpoints = (None if checkpoint_dir is None
                   else Checkpoints(str(checkpoint_dir), resume=resume))
    results, traces, snapshots, checks = shift_study(
        _material(material), hold, motion, fill=fill, fidelity=fidelity, fillings=fillings,
        seed=seed, jobs=jobs, executor=executor, search=search, progress=progress, ship=ship,
        waves=waves, checkpoints=checkpoints, threshold_d=threshold_d, scale=scale)
    return Shift(results, traces, snapshots, ship=ship, checks=checks, checkpoints=checkpoints)


def export_lammps(material, out, test="tilt", fidelity="standard", *, full_box=False,
                  dimension=2, depth_d=None, fillings=1, seed=0, speed_m_per_s=None,
                  rate_deg_per_s=TILT_RATE_DEG_PER_S, frequency_hz=None, amplitude_m=0.10,
                  fill_fraction=0.5, measure_cycles=None):
    """Write a LAMMPS deck and data files of the tool's own scene into ``out`` (what
    ``imsbc-tool export-lammps`` writes; :mod:`imsbc_tool.export.lammps`): ``test`` 'tilt'
    (``fillings`` filled boxes, seeds ``seed``, ``seed + 1``, ...), 'collision' (two mean
    particles at ``speed_m_per_s`` [m/s]), or 'sway' / 'heave' (the filled tank of seed
    ``seed`` shaken at ``frequency_hz`` [Hz] and ``amplitude_m`` [m], filled to
    ``fill_fraction``; :mod:`imsbc_tool.export.lammps_shake`). Returns the manifest
    (export.json)."""
    from .export.lammps import export, export_fidelity
    if test in ("sway", "heave") and full_box:
        raise ValueError(f"--full-box: the tilting box's; --test {test} shakes the seed's "
                         "tank (--fidelity quick|standard|reference)")
    fid = export_fidelity(fidelity, full_box, dimension, depth_d)
    return export(_material(material), test, fid, out, seeds=range(seed, seed + fillings),
                  speed_m_per_s=speed_m_per_s, rate_deg_per_s=rate_deg_per_s,
                  frequency_hz=frequency_hz, amplitude_m=amplitude_m,
                  fill_fraction=fill_fraction, measure_cycles=measure_cycles)


def import_lammps(folder, beam_m=None):
    """The :class:`Assessment` of an export's LAMMPS runs in ``folder``: for a tilt, the
    tool's onset detector, classification and report on LAMMPS's mass-centre traces; for
    sway or heave, the tool's response measure of the one shaking run
    (``results['provenance']['engine']`` names LAMMPS, its version and MPI ranks)."""
    from .export.lammps_import import import_tilt, read_manifest
    from .export.lammps_shake import AXES, import_shake
    if read_manifest(folder).get("test") in AXES:
        results, outputs = import_shake(folder)
    else:
        results, outputs = import_tilt(folder, beam_m=beam_m)
    return Assessment(results, outputs)
