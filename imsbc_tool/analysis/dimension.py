"""The dimension (the 2D plane against a 3D slab) as a source of uncertainty of the angle
of repose (pure functions).

The Code's box is 3D; a 2D assessment tilts one plane of spheres. The difference was
measured (issue 12, item 6) on the bundled materials of :data:`SERIES`: the tilt onset of
the plane against a periodic slab of the same cross-section, at quick's contacts and box
(32 d), 0.3 deg/s, the same seeds. :func:`dimension_component` counts it for a 2D
assessment as an uncorrected known bias (u = sqrt(b^2 + se^2), the rule of the box's
length and of the fidelity's error,
:func:`imsbc_tool.analysis.uncertainty.bias_uncertainty`), taking for every cargo the
material whose difference is the largest in that sense (the difference was not found to
be one number across materials, so the largest measured stands for an unmeasured one).

Each material is held against its deepest slab measured, at least :data:`SLAB_DEPTH_D`
diameters deep (glass beads: 12 d, wheat: 6 d). What it assumes, and says in its basis:
that slab stands for the 3D bed (a deeper slab, and the Code's box with its side walls,
are stated as not counted); the difference measured in the 32 d box at quick's contacts
holds in the presets' other boxes and contacts.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .uncertainty import Component, bias_uncertainty, mean_difference, student_t

__all__ = ["DimensionRow", "SERIES", "SLAB_DEPTH_D", "dimension_component", "dimension_note"]


@dataclass(frozen=True)
class DimensionRow:
    """One measured row: ``depth_d`` (0: the 2D plane; D: a periodic slab D mean diameters
    deep), the mean onset ``angle_deg`` [deg] of ``fillings`` fillings with sample std
    ``std_deg`` [deg]."""
    depth_d: float
    angle_deg: float
    std_deg: float
    fillings: int

    def __post_init__(self):
        if not (isinstance(self.fillings, int) and self.fillings >= 2):
            raise ValueError(f"DimensionRow.fillings = {self.fillings!r}: a spread needs at "
                             "least 2 fillings")
        for name in ("depth_d", "angle_deg", "std_deg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and (value >= 0 or name == "angle_deg")):
                raise ValueError(f"DimensionRow.{name} = {value!r}: must be a finite number"
                                 + ("" if name == "angle_deg" else " >= 0"))


SLAB_DEPTH_D = 6.0      # the shallowest slab a 2D assessment is held against [mean diameters]

# Measured at quick's contacts and box (32 d), 0.3 deg/s, 4 fillings, seeds 0 to 3; the
# committed studies reports/trade/<study>/ of STUDIES, by
#   imsbc-tool trade materials/<m>.yaml --tests tilt --base quick --vary depth_d=0,6
#     --reference depth_d=0 --fillings 4 --out reports/trade/<study>
# (glass beads' first study also a 3 d row, wheat's a 4 d row; glass beads' second
# --vary depth_d=0,12,6). Each entry is one study, its rows paired on the same seeds:
# glass beads' first ran at quick's Rayleigh fraction before issue 16 (0.2), its second
# and wheat's at today's (0.3).
SERIES: dict[str, tuple[DimensionRow, ...]] = {
    "glass beads (3 mm, Cundall-Strack), quick at 0.2 of the Rayleigh time": (
        DimensionRow(0.0, 25.455, 2.144, 4), DimensionRow(3.0, 27.009, 2.868, 4),
        DimensionRow(6.0, 26.571, 1.539, 4)),
    "glass beads (3 mm, Cundall-Strack)": (
        DimensionRow(0.0, 22.780, 1.142, 4), DimensionRow(6.0, 25.821, 1.881, 4),
        DimensionRow(12.0, 26.025, 1.257, 4)),
    "wheat (4.3 mm, Cundall-Strack, rolling resistance)": (
        DimensionRow(0.0, 35.452, 3.045, 4), DimensionRow(4.0, 38.156, 2.560, 4),
        DimensionRow(6.0, 37.095, 1.664, 4)),
}
STUDIES = {      # the committed study of each SERIES entry, under reports/trade/
    "glass beads (3 mm, Cundall-Strack), quick at 0.2 of the Rayleigh time":
        "glass_beads_dimension",
    "glass beads (3 mm, Cundall-Strack)": "glass_beads_dimension_12d",
    "wheat (4.3 mm, Cundall-Strack, rolling resistance)": "wheat_dimension",
}


def _difference(rows, depth_d):
    """(b, se, parts, plane, slab) of the plane against the deepest slab at least
    ``depth_d`` deep in ``rows`` (b [deg] the plane's mean minus the slab's, se [deg] its
    standard error, parts the rows' (std_deg, fillings)), or None when either was not
    measured."""
    plane = next((r for r in rows if r.depth_d == 0), None)
    slabs = [r for r in rows if r.depth_d >= depth_d]
    if plane is None or not slabs:
        return None
    slab = max(slabs, key=lambda r: r.depth_d)
    return (*mean_difference(plane, slab), plane, slab)


def dimension_component(dimension: int, depth_d: float = 0.0, side_walls: bool = False
                        ) -> tuple[Component | None, str | None]:
    """The bias of a ``dimension`` 2 assessment against the :data:`SLAB_DEPTH_D` slab:
    (component, None), or (None, the reason it is not counted: a 3D box, or no
    measurement)."""
    if dimension == 3:
        box = ("the box with side walls" if side_walls
               else f"a periodic slab {depth_d:g} mean diameters deep")
        return None, (f"this assessment tilts {box}; the plane's difference from a slab is "
                      "not counted for it")
    measured = {name: _difference(rows, SLAB_DEPTH_D) for name, rows in SERIES.items()}
    measured = {k: v for k, v in measured.items() if v is not None}
    if not measured:
        return None, (f"the plane's difference from a slab at least {SLAB_DEPTH_D:g} d "
                      "deep was not measured")
    per = {}
    for name, (b, se, parts, plane, slab) in measured.items():
        u, dof = bias_uncertainty(b, se, parts)
        per[name] = (u, dof, b, se, plane, slab)
    name = max(per, key=lambda k: per[k][0])
    u, dof, b, se, plane, slab = per[name]
    others = "; ".join(f"{k} ({v[5].depth_d:g} d): {v[2]:+.2f} +- {v[3]:.2f} deg"
                       for k, v in per.items() if k != name)
    basis = (f"the 2D plane against a periodic slab {slab.depth_d:g} mean diameters deep "
             f"(each material's deepest measured), measured at quick's contacts in the "
             f"32 d box, 0.3 deg/s, the same seeds: "
             f"{name} {plane.angle_deg:.1f} against {slab.angle_deg:.1f} deg "
             f"({plane.fillings} and {slab.fillings} fillings), difference {b:+.2f} deg, "
             f"standard error {se:.2f} deg, the largest u of the materials measured"
             + (f" (the others: {others})" if others else "")
             + f"; u = sqrt(b^2 + se^2), not corrected, taken to hold for every cargo; "
             f"{dof:.1f} degrees of freedom")
    return Component("dimension", "dimension", u, dof, student_t(dof), basis), None


def dimension_note(dimension: int, depth_d: float = 0.0, side_walls: bool = False) -> str:
    """What of the dimension stays uncounted, in one sentence."""
    if dimension == 3 and side_walls:
        return ("Not counted: the difference between this box with side walls, at this "
                "scale, and the Code's full-size box.")
    if dimension == 3:
        return (f"Not counted: the difference between this {depth_d:g} d periodic slab and "
                "the Code's box with its front and back walls.")
    deepest = max([SLAB_DEPTH_D] + [r.depth_d for rows in SERIES.values() for r in rows])
    return (f"Not counted: the difference between a {deepest:g} d slab "
            "and a deeper one, and the Code's box with its front and back walls.")
