"""Speed against accuracy: the same assessment at several fidelities (presets, or one knob
varied on a base preset), each number's difference from a reference run, and the runtime.

Each row's results.json is kept in ``DIR/rows/<label>/``; with ``resume`` a row whose file
matches (same material file, fidelity, tests, rate, seed) is read back instead of rerun,
and a row that was interrupted continues from its finished fillings and shaking runs (its
checkpoints), so an interrupted study continues where it stopped.
"""
import dataclasses
import math
import re
from pathlib import Path

from ..fidelity import MIN_DEPTH_D, SEARCHES, get_preset
from ..regulation.constants import TILT_RATE_DEG_PER_S
from ..storage import Checkpoints, material_key, read_json, write_json
from .assessment import assess

TRADE_SCHEMA = "imsbc-tool/trade/1"

# knob -> (where it applies, type, allowed values or None, what it is)
KNOBS = {
    "overlap_bound": ("fidelity", float, None,
                      "static-overlap bound / d that sets the stiffness scale (smaller: stiffer)"),
    "dt_fraction": ("fidelity", float, None, "dt / Hertz contact time"),
    "rayleigh_fraction": ("fidelity", float, None,
                          "dt / Rayleigh time (the binding bound at standard and reference)"),
    "box_scale": ("fidelity", float, None,
                  "tilting box / the regulatory 600 x 200 mm (sets the particle count; "
                  "overrides the preset's box_length_d)"),
    "box_length_d": ("fidelity", float, None,
                     "tilting box length in mean grain diameters (the presets': 32 quick, "
                     "64 standard and reference), at most the Code's 600 mm"),
    "tank_length_d": ("fidelity", float, None,
                      "shaking tank length in mean grain diameters (the presets': 48 quick, "
                      "64 standard and reference), at most the Code's 600 mm"),
    "integrator": ("fidelity", str, ("verlet", "gear"), "time integrator"),
    "fillings": ("fidelity", int, None, "independent fillings of the tilting box"),
    "hw_implicit": ("fidelity", bool, (True, False), "semi-implicit Haff-Werner branch"),
    "cs_implicit": ("fidelity", bool, (True, False),
                    "semi-implicit Cundall-Strack tangential damping"),
    "tangential": ("material", str, ("haff_werner", "cundall_strack"), "tangential contact law"),
    "search": ("fidelity", str, SEARCHES,
               "critical-frequency search: the seed's sweep, or from the physical anchor"),
    "search_tolerance_hz": ("fidelity", float, None,
                            "a critical-frequency search's final bracket [Hz] (the presets': "
                            "0.06 quick, 0.02 standard and reference; also the anchored "
                            "heave pair's width, unless heave_pair_rel is set)"),
    "sway_pair_rel": ("fidelity", float, None,
                      "an anchored sway search's first pair, anchor -+ this fraction (the "
                      "presets': 0.10 quick, 0.05 otherwise; below 1)"),
    "heave_pair_rel": ("fidelity", float, None,
                       "an anchored heave search's first pair: Gamma = 1 and this fraction "
                       "above it (the presets': one final bracket above it; below 1)"),
    "rate_deg_per_s": ("assess", float, None, "tilt rate [deg/s]"),
    "pretilt_until_deg": ("fidelity", float, None,
                          "fast approach up to this tilt [deg] (0: the test rate throughout)"),
    "depth_d": ("dimension", float, None,
                "the tilting box in 3D as a periodic slab this many mean diameters deep "
                f"(0: the 2D plane; else at least {MIN_DEPTH_D:g}; the shaking tank too)"),
    "side_walls": ("dimension", bool, (True, False),
                   "true: the tilting box in 3D, the Code's box with front and back walls "
                   "400/600 of its length apart (false: the 2D plane; the shaking tank too)"),
}
ZERO_ALLOWED = {"pretilt_until_deg", "depth_d"}     # knobs for which 0 means "off"
# the fractions of an anchored search's first pair, and why each must stay below 1
BELOW_ONE = {"sway_pair_rel": "the pair is the anchor -+ this fraction of it",
             "heave_pair_rel": "the pair's upper point is the anchor x (1 + this fraction)"}


@dataclasses.dataclass(frozen=True)
class Variant:
    """One row of a study: ``label``, the preset it starts from, and an optional knob."""
    label: str
    preset: str
    knob: str | None = None
    value: object = None

    def describe(self):
        return ({"preset": self.preset} if self.knob is None
                else {"preset": self.preset, "knob": self.knob, "value": self.value})


def knob_variant(knob, value, base, label=None):
    """The row of ``knob`` = ``value`` on preset ``base``, labelled ``label`` (default
    'knob=value'); ValueError naming the knob, the value and what is allowed."""
    if knob not in KNOBS:
        raise ValueError(f"unknown knob {knob!r}; choose one of {', '.join(KNOBS)}")
    get_preset(base)
    _, kind, allowed, _ = KNOBS[knob]
    if kind in (float, int) and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = kind(value)
    if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
        raise ValueError(f"knob {knob}: {value!r} is not a {kind.__name__}")
    if allowed is not None and value not in allowed:
        raise ValueError(f"knob {knob}: {value!r} is not one of "
                         f"{', '.join(str(a) for a in allowed)}")
    if kind in (float, int) and knob in ZERO_ALLOWED:
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"knob {knob}: {value!r} must be a number >= 0")
    elif kind in (float, int) and not (math.isfinite(value) and value > 0):
        raise ValueError(f"knob {knob}: {value!r} must be a positive number")
    if knob == "depth_d" and 0 < value < MIN_DEPTH_D:
        raise ValueError(f"knob depth_d: {value!r} is neither 0 (the 2D plane) nor a "
                         f"slab's depth of at least {MIN_DEPTH_D:g} mean diameters (the "
                         "engine's period must exceed twice its neighbour cut-off)")
    if knob in BELOW_ONE and not value < 1:
        raise ValueError(f"knob {knob}: {value!r} must be below 1 ({BELOW_ONE[knob]})")
    if label is None:
        label = f"{knob}={value:g}" if kind in (float, int) else f"{knob}={value}"
    return Variant(label, base, knob, value)


def preset_variant(name):
    """The row of preset ``name``; ValueError naming the presets."""
    get_preset(name)
    return Variant(name, name)


def realise(variant, material, rate_deg_per_s):
    """(Fidelity, Material, rate) of a variant."""
    fid = get_preset(variant.preset)
    if variant.knob is None:
        return fid, material, rate_deg_per_s
    where = KNOBS[variant.knob][0]
    if where == "fidelity":
        fid = dataclasses.replace(fid, name=f"{fid.name}+{variant.label}",
                                  **{variant.knob: variant.value})
    elif where == "dimension":
        # 0: the base preset's plane; D > 0: the same numbers, the box a slab D deep
        fid = dataclasses.replace(fid, name=f"{fid.name}+{variant.label}")
        if variant.knob == "side_walls":
            fid = fid.in_3d(side_walls=True) if variant.value else fid
        elif variant.value:
            fid = fid.in_3d(variant.value)
    elif where == "material":
        if variant.value == "haff_werner" and material.shear_damping_n_s_per_m is None:
            raise ValueError(f"--vary tangential=haff_werner: {material.path} has no "
                             "contact.shear_damping_n_s_per_m, which Haff-Werner needs")
        material = material.with_overrides(tangential=variant.value)
    else:
        rate_deg_per_s = variant.value
    return fid, material, rate_deg_per_s


def check_rows(variants, material, tests, rate_deg_per_s):
    """Refuse, before any row runs, a study whose rows cannot all run: a 3D row (a slab,
    ``depth_d`` > 0) too shallow for this material's largest particles, or a shaking tank
    that cannot be built (:func:`.assessment.check_tank`). ValueError naming the row, the
    value and what is allowed."""
    from .assessment import SHAKING_TESTS, check_tank
    from .tilting_box import box_scene
    shaking = [t for t in tests if t in SHAKING_TESTS]
    for v in variants:
        fid, mat, _ = realise(v, material, rate_deg_per_s)
        try:
            if fid.dimension == 3:
                box_scene(mat, fid)
            if shaking:
                check_tank(mat, fid, shaking)
        except ValueError as exc:
            raise ValueError(f"row {v.label}: {exc}") from None


def _slug(label):
    return re.sub(r"[^A-Za-z0-9_.=+-]", "_", label)


def _key(material, fid, tests, rate, seed, fillings):
    return {"material": material_key(material), "fidelity": fid.todict(),
            "tests": list(tests), "rate_deg_per_s": rate, "seed": seed, "fillings": fillings}


def _numbers(results):
    tilt = results.get("tilt") or {}
    out = {"angle_of_repose_deg": tilt.get("angle_of_repose_deg"),
           "angle_std_deg": tilt.get("std_deg"),
           "fillings": len(tilt.get("fillings") or []),
           "particles": tilt.get("particles"),
           "runtime_s": results["runtime_s"], "failures": results.get("failures", []),
           # the settings the row ran with, so that a study is only applied to an
           # assessment at the same settings (a preset's values can change between
           # versions: analysis.uncertainty.fidelity_component)
           "fidelity": {k: v for k, v in (results.get("fidelity") or {}).items()
                        if k != "preset"}}
    for axis in ("sway", "heave"):
        section = results.get(axis) or {}
        out[f"{axis}_critical_frequency_hz"] = section.get("critical_frequency_hz")
        bracket = section.get("bracket_hz") or (None, None)
        out[f"{axis}_half_bracket_hz"] = (0.5 * (bracket[1] - bracket[0]) if None not in
                                          bracket and out[f"{axis}_critical_frequency_hz"]
                                          is not None else None)
    return out


def _run_row(variant, material, tests, rate, seed, fillings, jobs, folder, resume,
             executor=None):
    fid, mat, rate_v = realise(variant, material, rate)
    key = _key(mat, fid, tests, rate_v, seed, fillings)
    path = Path(folder) / "rows" / _slug(variant.label) / "results.json"
    if resume:
        stored = read_json(path)
        if stored and stored.get("trade_key") == key and not stored.get("interrupted"):
            return stored, True
    checkpoints = Checkpoints(str(path.parent / ".checkpoint"), resume=resume)
    results, _ = assess(mat, tests=tests, fidelity=fid, rate_deg_per_s=rate_v,
                        fillings=fillings, seed=seed, jobs=jobs, checkpoints=checkpoints,
                        executor=executor)
    results["trade_key"] = key
    write_json(path, results)           # the row's own checkpoint (read back on --resume)
    if not results.get("interrupted"):
        checkpoints.clear()
    return results, False


def _errors(row, ref):
    out = {}
    a, b = row["angle_of_repose_deg"], ref["angle_of_repose_deg"]
    out["error_angle_deg"] = None if a is None or b is None else a - b
    se = [n["angle_std_deg"] / math.sqrt(n["fillings"]) for n in (row, ref)
          if n["angle_std_deg"] is not None and n["fillings"]]
    out["error_angle_se_deg"] = math.sqrt(sum(s * s for s in se)) if len(se) == 2 else None
    for axis in ("sway", "heave"):
        f, g = row[f"{axis}_critical_frequency_hz"], ref[f"{axis}_critical_frequency_hz"]
        out[f"error_{axis}_rel"] = None if f is None or g is None else f / g - 1.0
        # each frequency is its final bracket's midpoint, within half the bracket of the
        # crossing: a difference below the sum of both half-widths is not resolved
        w = [n.get(f"{axis}_half_bracket_hz") for n in (row, ref)]
        out[f"error_{axis}_resolution_rel"] = (None if f is None or g is None or None in w
                                               else (w[0] + w[1]) / g)
    out["speedup"] = ref["runtime_s"] / row["runtime_s"] if row["runtime_s"] > 0 else None
    return out


def trade_study(material, variants, reference, tests=("tilt", "sway", "heave"),
                rate_deg_per_s=TILT_RATE_DEG_PER_S, fillings=None, seed=0, jobs=None,
                folder="reports/trade", resume=False, log=None, executor=None):
    """Run every variant and the reference; returns the trade dictionary (schema
    imsbc-tool/trade/1): rows with runtime, numbers and differences from the reference."""
    log = log or (lambda text: None)
    order = [reference] + [v for v in variants if v != reference]
    check_rows(order, material, tests, rate_deg_per_s)     # before hours of rows
    measured = {}
    for k, v in enumerate(order):
        log(f"[{k + 1}/{len(order)}] {v.label}")
        results, reused = _run_row(v, material, tests, rate_deg_per_s, seed, fillings, jobs,
                                   folder, resume, executor)
        measured[v] = {**_numbers(results), "reused": reused,
                       "interrupted": bool(results.get("interrupted"))}
        if results.get("interrupted"):
            break
    ref = measured[reference]
    rows = []
    for v in variants:
        if v not in measured:
            continue
        row = {"label": v.label, **v.describe(), **measured[v], **_errors(measured[v], ref)}
        rows.append(row)
    return {"schema": TRADE_SCHEMA, "material": {"name": material.name, "file": material.path,
                                                  "sha256": material.sha256},
            "tests": list(tests), "rate_deg_per_s": rate_deg_per_s, "seed": seed,
            "reference": {"label": reference.label, **reference.describe(), **ref},
            "rows": rows,
            "interrupted": any(m["interrupted"] for m in measured.values()) or len(
                measured) < len(order)}


class TradeStudyError(ValueError):
    """A trade study file given to ``assess --trade-study`` is missing, unreadable or not
    a trade study (schema imsbc-tool/trade/1)."""


TRADE_STUDY_KEYS = {"material": dict, "tests": list, "rate_deg_per_s": (int, float),
                    "reference": dict, "rows": list}


def read_trade_study(path):
    """The trade dictionary of ``path`` (a trade.json ``imsbc-tool trade`` wrote), for an
    assessment's fidelity error; TradeStudyError naming the file, the key and what is
    allowed. Whether it applies to an assessment (the same material file, the tilt, the
    preset) is decided by :func:`imsbc_tool.analysis.uncertainty.fidelity_component`."""
    import json
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TradeStudyError(f"{path}: cannot read the trade study: "
                              f"{getattr(exc, 'strerror', None) or exc}") from None
    try:
        study = json.loads(text)
    except json.JSONDecodeError as exc:
        raise TradeStudyError(f"{path}: not JSON ({exc.msg} at line {exc.lineno}): must be "
                              "a trade.json written by imsbc-tool trade") from None
    if not isinstance(study, dict) or study.get("schema") != TRADE_SCHEMA:
        got = study.get("schema") if isinstance(study, dict) else type(study).__name__
        raise TradeStudyError(f"{path}: schema = {got!r}: must be {TRADE_SCHEMA!r} (a "
                              "trade.json written by imsbc-tool trade)")
    for key, kind in TRADE_STUDY_KEYS.items():
        if not isinstance(study.get(key), kind) or isinstance(study.get(key), bool):
            raise TradeStudyError(f"{path}: {key} = {study.get(key)!r}: must be a "
                                  f"{getattr(kind, '__name__', 'number')} (a trade.json "
                                  "written by imsbc-tool trade)")
    if not all(isinstance(r, dict) for r in study["rows"]):
        raise TradeStudyError(f"{path}: rows: must be a list of mappings (a trade.json "
                              "written by imsbc-tool trade)")
    return study
