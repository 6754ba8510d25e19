"""Regulatory numbers and wording in one place, with units.

Every number or sentence the regulation module relies on is defined here once, so that a
fact found to be wrong can be corrected in one line. Facts that /work/shared/REGULATION.md
marks *unconfirmed* carry the comment ``# UNCONFIRMED`` and are listed in
:data:`UNCONFIRMED`.

Sources (see REGULATION.md): IMSBC Code, res. MSC.268(85) as amended, Section 5 (trimming)
and Appendix 2 (test procedures), wording as reproduced by imorules.com, North P&I
(drycargomag.com), marinegyaan.com and imsbc.nl; International Grain Code, res. MSC.23(59).
Paragraph numbers are not cited because they are unconfirmed.
"""

from __future__ import annotations

# --- trimming bands by angle of repose (IMSBC Code Section 5) ---------------------------
# Each band's upper bound is inclusive: 30.0 deg is in LE30, 35.0 deg is in 30TO35.
AOR_GRAIN_MAX_DEG = 30.0        # upper (inclusive) edge of the "flows like grain" band [deg]
AOR_MID_MAX_DEG = 35.0          # upper (inclusive) edge of the 1.5 m band [deg]
AOR_MIN_DEG = 0.0               # smallest admissible angle of repose [deg]
AOR_MAX_DEG = 90.0              # largest admissible angle of repose [deg]

BAND_LE30 = "le30"              # AoR <= 30 deg
BAND_30TO35 = "30to35"          # 30 deg < AoR <= 35 deg
BAND_GT35 = "gt35"              # AoR > 35 deg
BAND_NOT_APPLICABLE = "not_applicable"  # cohesive cargo: angle-of-repose rules do not apply
BANDS = (BAND_LE30, BAND_30TO35, BAND_GT35)   # ordered from lowest to highest angle
BAND_EDGES_DEG = (AOR_GRAIN_MAX_DEG, AOR_MID_MAX_DEG)  # inclusive upper edges of BANDS[:-1]

TRIM_BEAM_FRACTION = 0.1        # dh <= B * 0.1, i.e. B/10 [-]
TRIM_DH_CAP_30TO35_M = 1.5      # cap on surface unevenness dh, 30 < AoR <= 35 [m]
TRIM_DH_CAP_GT35_M = 2.0        # cap on surface unevenness dh, AoR > 35 [m]
TRIM_DH_CAP_M = {BAND_30TO35: TRIM_DH_CAP_30TO35_M, BAND_GT35: TRIM_DH_CAP_GT35_M}

TRIMMING_PARAGRAPH = "5.3.x"    # UNCONFIRMED: believed paragraph numbers; never cited in text

# Wording of the trimming provisions (cite the words, not the paragraph numbers). Checked
# against the retrievable reproduction of the Code's section 5 (trimming procedures) on
# marinegyaan.com ("What is Trimming procedure as per IMSBC code?"), not against a printed
# edition: the wording of "or ... trimming equipment approved by the competent authority"
# is that text's; older texts (the BC Code) put it as an alternative "when dh cannot be
# measured", which this tool could not confirm for the IMSBC Code and does not print.
PROVISION_TEXT = {
    BAND_LE30: (
        "Angle of repose <= 30 deg: these cargoes, which flow freely like grain, are carried "
        "according to the provisions applicable to the stowage of grain cargoes (for a ship, "
        "the International Grain Code); the density "
        "of the cargo is taken into account when determining the scantlings and securing "
        "arrangements of divisions and bin bulkheads and the stability effect of free cargo "
        "surfaces (IMSBC Code, section 5)."
    ),
    BAND_30TO35: (
        "Angle of repose > 30 deg to 35 deg inclusive: the unevenness of the cargo surface, "
        "measured as the vertical distance dh between its highest and lowest levels, does "
        "not exceed B/10, B being the ship's beam in metres, with a maximum of 1.5 m; or the "
        "loading is carried out with trimming equipment approved by the competent authority "
        "(IMSBC Code, section 5)."
    ),
    BAND_GT35: (
        "Angle of repose > 35 deg: the unevenness of the cargo surface, measured as the "
        "vertical distance dh between its highest and lowest levels, does not exceed B/10, "
        "B being the ship's beam in metres, with a maximum of 2 m; or the loading is carried "
        "out with trimming equipment approved by the competent authority (IMSBC Code, "
        "section 5)."
    ),
    BAND_NOT_APPLICABLE: (
        "Cohesive cargo (schedule angle of repose 'Not applicable'): the angle-of-repose "
        "trimming provisions for non-cohesive cargoes do not apply and the cargo is not "
        "classified by angle of repose; refer to the cargo's individual schedule."
    ),
}

# Why the lower band is the conservative one when a measurement straddles an edge.
CONSERVATIVE_REASON = (
    "Borderline: the 95 % interval of the mean angle of repose spans bands {bands}. The "
    "provision of the lower band ({lower}) is applied as the conservative one: a lower angle "
    "of repose means the cargo may flow more freely than measured. The <= 30 deg band is the "
    "most onerous treatment (the cargo is treated as free-flowing like grain, with "
    "grain-shift stability calculations under the International Grain Code), and between the "
    "other two bands the 30-35 deg band has the tighter cap on dh (1.5 m instead of 2 m)."
)

TRIMMING_SOURCE = (
    "IMSBC Code (res. MSC.268(85), as amended), Section 5, trimming of non-cohesive cargoes "
    "by angle of repose; wording as reproduced by North P&I, marinegyaan.com and imsbc.nl "
    "(paragraph numbers unconfirmed)."
)

SCHEDULE_GUIDANCE_NOTE = (
    "Since amendment 05-19 a schedule's physical properties (size, angle of repose, bulk "
    "density, stowage factor) are non-mandatory guidance; the tested value governs."
)

# --- uncertainty of a measured angle ---------------------------------------------------
CI_LEVEL = 0.95                 # two-sided confidence level of the reported interval [-]
CI_T_QUANTILE = 0.975           # Student-t quantile for CI_LEVEL: (1 + 0.95) / 2 [-]
CI_Z_95 = 1.96                  # normal coverage factor for 95 % [-]
N_FILLINGS_MIN = 2              # fewest fillings that give a sample standard deviation [-]
EDGE_TOL_DEG = 1e-9             # a value within this of a band edge counts as on it
                                # (floating-point round-off of mean +- k*s only) [deg]
INTERVAL_STUDENT_T = "student_t_mean"   # mean +- t(0.975, n-1) * s / sqrt(n)
INTERVAL_NORMAL = "normal_1.96_std"     # angle +- 1.96 * std (std = standard uncertainty)

# --- tilting box test (IMSBC Appendix 2, section 2.1) ----------------------------------
TILT_MAX_PARTICLE_SIZE_MM = 10.0    # test applies to particles smaller than this [mm]
TILT_RATE_DEG_PER_S = 0.3           # tilting rate, "approximately" [deg/s]
TILT_RANGE_MIN_DEG = 50.0           # the box must tilt through at least this [deg]
TILT_READ_RESOLUTION_DEG = 0.5      # the angle is read to this [deg]
TILT_BOX_LENGTH_MM = 600.0          # box length (inside/outside not stated) [mm]
TILT_BOX_WIDTH_MM = 400.0           # box width [mm]
TILT_BOX_HEIGHT_MM = 200.0          # box height [mm]
TILT_GRATING_OPENING_MM = (30.0, 30.0, 25.0)  # bottom grating openings [mm]
TILT_DEFAULT_FILLINGS = 3           # UNCONFIRMED: repeats/averaging not in the Code text;
                                    # the tool's default number of independent fillings [-]
TILT_ONSET_DEFINITION = (
    "the angle between the horizontal and the top of the test box when the material in the "
    "box just begins to slide in bulk"
)

# --- shipboard (cone) test (IMSBC Appendix 2, section 2.2) -----------------------------
CONE_SUBSAMPLES = 3                 # number of cones [-]
CONE_READINGS_PER_CONE = 4          # readings per cone, at half height [-]
CONE_TO_TILT_CONVERSION = None      # UNCONFIRMED: the Code's cone -> tilting-box formula is
                                    # not confirmed; deliberately not implemented

# --- International Grain Code (res. MSC.23(59)) ----------------------------------------
GRAIN_SHIFT_FILLED_DEG = 15.0       # UNCONFIRMED: assumed surface shift, filled trimmed
                                    # compartment, to the horizontal [deg]
GRAIN_SHIFT_PARTLY_FILLED_DEG = 25.0  # UNCONFIRMED: assumed surface shift, partly filled
                                    # compartment, to the horizontal [deg]
GRAIN_HEEL_MAX_DEG = 12.0           # heel due to grain shift, or deck-edge immersion angle
                                    # if less [deg]
GRAIN_RESIDUAL_AREA_MIN_M_RAD = 0.075  # residual area between heeling- and righting-arm
                                    # curves (to min(max-difference angle, 40 deg,
                                    # flooding angle)) [m rad]
GRAIN_RESIDUAL_AREA_LIMIT_DEG = 40.0  # upper angle bound of the residual area [deg]
GRAIN_GM_MIN_M = 0.30               # initial GM after free-surface correction [m]
# Vertical shift of the grain surface, allowed for by multiplying the transverse moment
# (REGULATION.md): partly filled 1.12; filled, trimmed: 1.0 when the ship's stability uses
# the volumetric centre of the whole cargo space as the cargo's centre of gravity (the
# Code's normal assumption, which already puts the cargo as high as it can be), 1.06 when
# the Administration lets the actual centre (allowing for the under-deck voids) be used.
GRAIN_FACTOR_PARTLY_FILLED = 1.12   # partly filled compartment [-]
GRAIN_FACTOR_FILLED_VOLUMETRIC_VCG = 1.0  # filled, VCG at the volumetric centre [-]
GRAIN_FACTOR_FILLED_ACTUAL_VCG = 1.06     # filled, VCG at the actual centre [-]
GRAIN_HATCHWAY_VOID_M = 0.150       # UNCONFIRMED: average void depth within a filled
                                    # hatchway, below the hatch cover or the top of the
                                    # coaming (whichever is lower), besides any void inside
                                    # the cover [m]
GRAIN_LAMBDA_40_RATIO = 0.8         # heeling arm at 40 deg / arm at 0 deg [-]
GRAIN_ARM_LINE_END_DEG = 40.0       # the heeling-arm line runs from 0 to this heel [deg]
GRAIN_FILL_FILLED = "filled"        # "filled compartment, trimmed"
GRAIN_FILL_PARTLY = "partly_filled"  # "partly filled compartment"
GRAIN_VCG_VOLUMETRIC = "volumetric"  # cargo VCG at the volumetric centre of the space
GRAIN_VCG_ACTUAL = "actual"          # cargo VCG at its actual centre (voids allowed for)
GRAIN_FACTOR_BASIS = {
    GRAIN_FILL_PARTLY: "partly filled: the transverse moment x 1.12 for the adverse effect "
                       "of the vertical shift of the grain surface",
    GRAIN_VCG_VOLUMETRIC: "filled, trimmed, the cargo's centre of gravity taken at the "
                          "volumetric centre of the whole cargo space (the Code's normal "
                          "assumption): no increase (x 1.0)",
    GRAIN_VCG_ACTUAL: "filled, trimmed, the cargo's actual centre of gravity used (voids "
                      "allowed for): the transverse moment x 1.06 for the vertical shift",
}
GRAIN_SOURCE = (
    "International Grain Code, res. MSC.23(59): assumed surface shift 15 deg (filled, "
    "trimmed) or 25 deg (partly filled); transverse moment x 1.12 (partly filled) or x 1.06 "
    "(filled, actual centre of gravity); heeling arm lambda_0 = VHM / (SF x displacement), "
    "lambda_40 = 0.8 lambda_0; wording as reproduced by imorules.com, marinegyaan.com and "
    "Watson, Practical Ship Design (paragraph numbers not cited: unconfirmed)."
)

GRAIN_STABILITY_SOURCE = (
    "International Grain Code, res. MSC.23(59), intact stability requirements: the angle of "
    "heel due to the shift of grain not greater than 12 deg or the angle at which the deck "
    "edge is immersed, whichever is less; the residual area between the heeling-arm and "
    "righting-arm curves up to the angle of the maximum difference between their ordinates, "
    "40 deg or the angle of flooding, whichever is least, not less than 0.075 m rad; the "
    "initial metacentric height, after correction for free surfaces, not less than 0.30 m "
    "(wording as reproduced by imorules.com; paragraph numbers not cited: unconfirmed)."
)
GRAIN_ARM_BEYOND_40_NOTE = (
    "The heeling-arm line is continued straight beyond 40 deg only to find the angle of "
    "the maximum difference (the tool's reading of the Code's figure; UNCONFIRMED)."
)

# --- cargo groups ----------------------------------------------------------------------
DRY_ONLY_LIMITATION = (
    "LIMITATION: this is a Group A cargo, which may liquefy (or undergo dynamic separation) "
    "if shipped above its Transportable Moisture Limit (TML). The discrete-element model "
    "used here is for dry granular cargo only: moisture content, TML and flow moisture "
    "point are outside its scope, and this assessment says nothing about the risk of "
    "liquefaction or dynamic separation."
)
GROUP_TEXT = {
    "A": "Group A: cargo which may liquefy (and, since amendment 06-21, undergo dynamic "
         "separation) if shipped at a moisture content above its Transportable Moisture "
         "Limit (TML).",
    "B": "Group B: cargo which possesses a chemical hazard that could give rise to a "
         "dangerous situation on a ship.",
    "C": "Group C: cargo which is neither liable to liquefy (Group A) nor possesses a "
         "chemical hazard (Group B).",
    "A and B": "Groups A and B: cargo which may liquefy (or undergo dynamic separation) "
               "above its TML and also possesses a chemical hazard.",
}
GROUPS = tuple(GROUP_TEXT)
GROUPS_LIABLE_TO_LIQUEFY = ("A", "A and B")   # groups needing DRY_ONLY_LIMITATION

UNCONFIRMED = {
    "TRIMMING_PARAGRAPH": "paragraph numbers of the trimming provisions (believed 5.3.x)",
    "TILT_DEFAULT_FILLINGS": "number of repeats and averaging in the tilting box test",
    "CONE_TO_TILT_CONVERSION": "formula converting a shipboard cone test to a tilting-box value",
    "GRAIN_SHIFT_FILLED_DEG": "assumed grain surface shift, filled compartment (15 deg)",
    "GRAIN_SHIFT_PARTLY_FILLED_DEG": "assumed grain surface shift, partly filled (25 deg)",
    "GRAIN_ARM_BEYOND_40_NOTE": "the heeling-arm line continued beyond 40 deg to find the "
                                "angle of maximum difference (the tool's reading)",
    "GRAIN_HATCHWAY_VOID_M": "void depth within a filled hatchway (150 mm; not in "
                             "REGULATION.md, read in secondary reproductions of Part B)",
}


# --- a cargo carried under the International Grain Code ----------------------------------
GRAIN_CODE_CONTEXT = (
    "This cargo is carried under the International Grain Code (res. MSC.23(59)), not under "
    "an IMSBC schedule, so no IMSBC angle-of-repose band or trimming limit applies. The "
    "Grain Code does not use the angle of repose: it assumes the grain surface shifts to "
    "{filled:g} deg from the horizontal in a filled, trimmed compartment and {partly:g} deg in "
    "a partly filled one, and requires that the heel from that shift stays at or below "
    "{heel:g} deg (or the deck-edge immersion angle if less), with a residual area of at "
    "least {area:g} m rad and an initial GM of at least {gm:.2f} m. The angle simulated here "
    "is context for that assumption (a material that slides at a low angle shifts readily), "
    "not a Code value."
).format(filled=GRAIN_SHIFT_FILLED_DEG, partly=GRAIN_SHIFT_PARTLY_FILLED_DEG,
         heel=GRAIN_HEEL_MAX_DEG, area=GRAIN_RESIDUAL_AREA_MIN_M_RAD, gm=GRAIN_GM_MIN_M)


# --- the report's header and statements --------------------------------------------------
IMSBC_EDITION = ("IMSBC Code, res. MSC.268(85), as amended (the amendment whose wording the "
                 "tool's texts follow is not confirmed here)")   # UNCONFIRMED: amendment
SCREENING_STATEMENT = (
    "Screening by simulation. The angle of repose that governs the carriage of a cargo is "
    "the one measured by the Code's tilting-box test (Appendix 2, 2.1) on the cargo to be "
    "shipped, declared by the shipper; this assessment does not replace that test.")
MOISTURE_AT_OR_ABOVE_TML = (
    "the declared moisture content {moisture:g} % is at or above the Transportable Moisture "
    "Limit {tml:g} %: a cargo that may liquefy must not be accepted for loading when its "
    "moisture content exceeds its TML (IMSBC Code, Section 7; paragraph numbers not "
    "confirmed here), and this dry-granular model says nothing about liquefaction, so it is "
    "not assessed")

