"""Fidelity presets: named sets of numbers that trade speed for accuracy.

The trade-off study (``imsbc-tool trade``) measures every preset's error against
``reference`` and its runtime.

Softening is stated as a bound on the characteristic overlap, not as a blind factor: the
static overlap of the most loaded contact at the bottom of a full box, as a fraction of
the mean diameter. The stiffness scale is derived from it (:func:`stiffness_scale_for`),
never stiffening a material and never softening one that already meets the bound.
"""
import math
from dataclasses import asdict, dataclass, replace

from .constants import STANDARD_GRAVITY
from .engine.config import RAYLEIGH_FRACTION
from .experiments.frequency_search import DEFAULT_ANCHOR_REL, DEFAULT_TOLERANCE_HZ
from .regulation.constants import TILT_BOX_LENGTH_MM, TILT_DEFAULT_FILLINGS
from .scenes.box import SEED_TANK_SCALE

PACKING_ROW_HEIGHT = math.sqrt(3.0) / 2.0   # hexagonal rows are 0.866 d apart
BOX_LENGTH_M = TILT_BOX_LENGTH_MM * 1e-3    # the Code's tilting box, 600 mm long
SEARCHES = ("sweep", "anchored")            # how a critical-frequency search starts
# a search's final bracket [Hz] and an anchored sway search's first pair (anchor -+ this
# fraction) unless a preset says otherwise: the search's own defaults
DEFAULT_SEARCH_TOLERANCE_HZ = DEFAULT_TOLERANCE_HZ
DEFAULT_SWAY_PAIR_REL = DEFAULT_ANCHOR_REL
DIMENSIONS = (2, 3)
DEFAULT_DEPTH_D = 4.0         # a slab's periodic depth [mean diameters] unless given
MIN_DEPTH_D = 3.0             # ... at least: the engine's period must exceed twice its
                              # neighbour cut-off, 2 (2 R_max + skin) ~ 2.8 d at spread 0.05
MIN_TANK_LENGTH_D = 19.0      # a shorter tank holds under 6 grain layers (the shaking
                              # tests' MIN_BED_LAYERS) even filled to 0.95: 19 / 3 x 0.95


@dataclass(frozen=True)
class Fidelity:
    """Numbers of one preset.

    overlap_bound: largest static overlap at the bottom of the bed / d (None: real
    modulus); dt_fraction: dt / Hertz contact time; box_length_d: the tilting box's length
    in mean grain diameters (its height a third of it, the Code's 600 x 200 mm shape), at
    most the Code's 600 mm (:meth:`box_scale_for`); box_scale: box size / the regulatory
    600 x 200 mm, which when given overrides box_length_d (a trade study's knob, a test's
    small box); integrator: 'verlet' or 'gear'; fillings: independent fillings of the
    tilting box; hw_implicit: semi-implicit Haff-Werner branch (lifts its dt bound);
    cs_implicit: semi-implicit Cundall-Strack tangential damping (its dt bound becomes an
    accuracy bound, ``engine.config.CS_IMPLICIT_STEP_GAIN`` times longer);
    pretilt_rate_deg_per_s and pretilt_until_fraction: tilt fast up to that fraction of
    the expected onset (see :mod:`experiments.tilting_box`), 0 for no pre-tilt;
    overlap_guard: the engine's overlap guard / d; rayleigh_fraction: dt is also at most
    this fraction of the Rayleigh time (at reference's 0.1 the binding bound for every
    bundled material; at standard's 0.3 for acetate and glass, while wheat's step is
    bound by the normal damping's resolution and the other damped Cundall-Strack cargoes'
    by their tangential damping; at quick's 0.3 the Hertz bound binds for acetate and
    glass, the tangential damping bound for the damped Cundall-Strack cargoes);
    search: how the critical-frequency searches start, ``sweep`` (the seed's frequencies
    0.2 to 2 Hz, then 2.5 and 3 Hz, whose traces make the seed's figures 5 and 7) or
    ``anchored`` (a pair around the physical anchor, Gamma = 1 for heave and Gamma =
    tan(SWAY_ANCHOR_ANGLE_DEG) for sway, stepping out from it; no figure-only runs);
    dimension: 2 (the seed's plane of spheres) or 3 (the tilting box and the shaking
    tank as slabs of their cross-sections, periodic along their depth,
    :class:`scenes.box.Slab`); depth_d: that
    depth in mean diameters (3D only; 0 in 2D); side_walls (3D only): the depth is not
    periodic but closed by front and back walls of wall particles (the Code's box,
    :class:`scenes.box.WalledBox`), ``depth_d`` mean diameters apart, or with depth_d 0
    the Code's 400 mm of its 600 mm length, scaled like the box; tank_length_d: the
    shaking tank's length in mean grain diameters (its height a third of it), at most
    the Code's 600 mm, or None: the seed's fixed 192 x 64 mm tank (:meth:`tank_scale_for`);
    search_tolerance_hz: the width of a critical-frequency search's final bracket [Hz]
    (its frequency is the bracket's midpoint, within half of it); sway_pair_rel: the
    half-width of an anchored sway search's first pair, relative to its anchor [-];
    heave_pair_rel: the upper point of an anchored heave search's first pair above Gamma
    = 1's frequency, relative to it [-], or None: one final bracket
    (``search_tolerance_hz``) above it, so that a first pair that brackets the crossing
    is the final bracket (``shaking.heave_pair_rel``).
    """
    name: str
    overlap_bound: float | None
    dt_fraction: float
    box_scale: float | None
    integrator: str
    fillings: int
    hw_implicit: bool
    pretilt_rate_deg_per_s: float
    pretilt_until_deg: float
    overlap_guard: float
    rayleigh_fraction: float = RAYLEIGH_FRACTION
    search: str = "sweep"
    dimension: int = 2
    depth_d: float = 0.0
    side_walls: bool = False
    box_length_d: float | None = None
    tank_length_d: float | None = None
    search_tolerance_hz: float = DEFAULT_SEARCH_TOLERANCE_HZ
    sway_pair_rel: float = DEFAULT_SWAY_PAIR_REL
    heave_pair_rel: float | None = None
    cs_implicit: bool = False

    def __post_init__(self):
        for what, x in (("box_scale", self.box_scale), ("box_length_d", self.box_length_d),
                        ("tank_length_d", self.tank_length_d)):
            if x is not None and not (isinstance(x, (int, float)) and not isinstance(x, bool)
                                      and math.isfinite(x) and x > 0):
                raise ValueError(f"Fidelity.{what} = {x!r}: must be a positive number")
        if self.tank_length_d is not None and self.tank_length_d < MIN_TANK_LENGTH_D:
            raise ValueError(f"Fidelity.tank_length_d = {self.tank_length_d!r}: must be at "
                             f"least {MIN_TANK_LENGTH_D:g} mean diameters (a shorter tank "
                             "holds under 6 grain layers even filled to 0.95)")
        if self.box_scale is None and self.box_length_d is None:
            raise ValueError("Fidelity: neither box_scale nor box_length_d is given; the "
                             "tilting box needs one of them")
        # (setting, value, upper bound, whether None is allowed)
        for what, x, hi, none_ok in (
                ("search_tolerance_hz", self.search_tolerance_hz, math.inf, False),
                ("sway_pair_rel", self.sway_pair_rel, 1.0, False),
                ("heave_pair_rel", self.heave_pair_rel, 1.0, True)):
            if none_ok and x is None:
                continue
            if not (isinstance(x, (int, float)) and not isinstance(x, bool)
                    and math.isfinite(x) and 0 < x < hi):
                raise ValueError(f"Fidelity.{what} = {x!r}: must be "
                                 + ("None or " if none_ok else "") + "a number above 0"
                                 + ("" if hi == math.inf else f" and below {hi:g}"))
        if self.search not in SEARCHES:
            raise ValueError(f"Fidelity.search = {self.search!r}: must be one of "
                             f"{', '.join(SEARCHES)}")
        if self.dimension not in DIMENSIONS:
            raise ValueError(f"Fidelity.dimension = {self.dimension!r}: must be 2 or 3")
        if self.dimension == 2 and self.depth_d != 0.0:
            raise ValueError(f"Fidelity.depth_d = {self.depth_d!r}: a 2D fidelity has no "
                             "depth; it must be 0 (set dimension=3 for a slab)")
        if not isinstance(self.side_walls, bool):
            raise ValueError(f"Fidelity.side_walls = {self.side_walls!r}: must be True or "
                             "False")
        if self.side_walls and self.dimension != 3:
            raise ValueError("Fidelity.side_walls = True: side walls close a 3D box's "
                             "depth; set dimension=3")
        if self.side_walls:
            if not (isinstance(self.depth_d, (int, float)) and math.isfinite(self.depth_d)
                    and (self.depth_d == 0 or self.depth_d >= MIN_DEPTH_D)):
                raise ValueError(f"Fidelity.depth_d = {self.depth_d!r}: the depth between "
                                 "side walls must be 0 (the Code's 400/600 of the box's "
                                 f"length) or a number of mean diameters >= {MIN_DEPTH_D:g}")
        elif self.dimension == 3 and not (isinstance(self.depth_d, (int, float))
                                          and math.isfinite(self.depth_d)
                                          and self.depth_d >= MIN_DEPTH_D):
            raise ValueError(f"Fidelity.depth_d = {self.depth_d!r}: a slab's periodic depth "
                             f"must be a number of mean diameters >= {MIN_DEPTH_D:g} (the "
                             "engine needs a period above twice its neighbour cut-off)")

    def in_3d(self, depth_d=None, side_walls=False):
        """This preset in 3D, every other number the same: a periodic slab ``depth_d``
        mean diameters deep (default DEFAULT_DEPTH_D), or with ``side_walls`` the box
        closed by front and back walls ``depth_d`` mean diameters apart (default 0: the
        Code's 400/600 of the box's length)."""
        if depth_d is None:
            depth_d = 0.0 if side_walls else DEFAULT_DEPTH_D
        return replace(self, dimension=3, depth_d=depth_d, side_walls=side_walls)

    def box_scale_for(self, diameter_m):
        """The tilting box / the Code's 600 x 200 mm for grains of mean diameter
        ``diameter_m`` [m]: ``box_scale`` when given, else ``box_length_d`` diameters long,
        at most the Code's own box (scale 1): a coarse cargo is never simulated in a box
        larger than the one the Code tests it in."""
        if self.box_scale is not None:
            return self.box_scale
        if not (math.isfinite(diameter_m) and diameter_m > 0):
            raise ValueError(f"diameter_m = {diameter_m!r}: must be a positive number")
        return min(1.0, self.box_length_d * diameter_m / BOX_LENGTH_M)

    def tank_scale_for(self, diameter_m):
        """The shaking tank / the Code's 600 x 200 mm cross-section for grains of mean
        diameter ``diameter_m`` [m]: the seed's SEED_TANK_SCALE (192 x 64 mm) when
        ``tank_length_d`` is None, else ``tank_length_d`` diameters long, at most scale 1."""
        if self.tank_length_d is None:
            return SEED_TANK_SCALE
        if not (math.isfinite(diameter_m) and diameter_m > 0):
            raise ValueError(f"diameter_m = {diameter_m!r}: must be a positive number")
        return min(1.0, self.tank_length_d * diameter_m / BOX_LENGTH_M)

    def todict(self):
        """The settings as a dictionary (results.json, checkpoint and trade-row keys).
        heave_pair_rel is left out where it has no effect (its default None without an
        anchored search), and cs_implicit at its default False, so the keys of the rows
        and checkpoints made before these settings existed are those they had, and
        ``--resume`` still finds them."""
        d = asdict(self)
        if self.heave_pair_rel is None and self.search != "anchored":
            del d["heave_pair_rel"]
        if not self.cs_implicit:
            del d["cs_implicit"]
        return d

    def contact_options(self):
        """This fidelity's contact-law settings, as keywords of
        :func:`imsbc_tool.scenes.material_contact`."""
        return dict(hw_implicit=self.hw_implicit, cs_implicit=self.cs_implicit)

    def engine_options(self):
        """This fidelity's engine settings, as keywords of Simulation and fill_box."""
        return dict(integrator=self.integrator, dt_fraction=self.dt_fraction,
                    rayleigh_fraction=self.rayleigh_fraction, overlap_max=self.overlap_guard)


# The tilting box in grain diameters (issue 16, item 2), so that a fine cargo costs what a
# coarse one does: 32 and 64 mean diameters long (for the 3 mm glass beads and acetate
# spheres the 96 x 32 and 192 x 64 mm boxes of the earlier fixed scales 0.16 and 0.32, so
# their numbers are unchanged). The onset falls with the box's length and has not levelled
# off at 128 d (reports/trade/*_box_size*/): the preset's box is biased high against a
# longer one, and that measured bias is a component of the complete uncertainty
# (analysis.box_size).
QUICK_BOX_LENGTH_D = 32.0
STANDARD_BOX_LENGTH_D = 64.0
# The shaking tank likewise (issue 16, item 2), measured on glass beads at quick's contacts
# (reports/trade/glass_beads_tank_size/): heave 1.606 Hz at 48, 64 and 128 d alike; sway
# 0.895, 0.908 and 0.868 Hz (+3.1 and +4.7 % against 128 d, the bisection's resolution
# 1.6 %), within quick's 10 % and standard's 5 %. 48 d costs 111 s against 177 s at 64 d
# for both searches. For the 3 mm cargoes 64 d is the seed's 192 x 64 mm tank exactly.
QUICK_TANK_LENGTH_D = 48.0
STANDARD_TANK_LENGTH_D = 64.0
# Quick's searches to its own accuracy (issue 16, item 3): a 0.06 Hz final bracket (the
# frequency within 0.03 Hz of the crossing: 3.4 % of a 0.88 Hz sway, 1.9 % of heave's
# 1.6 Hz, inside quick's 10 %) and a sway pair of anchor -+ 10 %, which brackets the
# bundled materials' sway crossings (0.88 to 1.18 Hz) or reaches them in one step out.
# Measured against 0.02 Hz and -+ 5 % in reports/trade/*_quick_search/.
QUICK_SEARCH_TOLERANCE_HZ = 0.06
QUICK_SWAY_PAIR_REL = 0.10
# Quick's step at 0.3 of the Rayleigh time (issue 16, item 3), where 0.1 t_c then binds
# for acetate and glass (1.43x and 1.47x the step of 0.2 t_R); wheat gains 1.14x (its
# tangential damping bound binds), urea prills, dry sand and iron-ore pellets nothing
# (that bound binds before and after). Measured against 0.2 on the same seeds
# (reports/trade/{cellulose_acetate,glass_beads}_quick_rayleigh/): tilt angle +0.55 +- 0.98
# deg (acetate, 12 fillings) and -0.70 +- 0.99 deg (glass, 8), no shift resolved; every
# critical frequency the same; 1.65x and 1.5x faster.
QUICK_RAYLEIGH_FRACTION = 0.3
# Standard's step at 0.3 of the Rayleigh time too (issue 16, item 4), measured against 0.2
# on the same seeds, 12 fillings a row (reports/trade/{cellulose_acetate,glass_beads}_
# standard_rayleigh{,_seed6}/): tilt angle +0.67 +- 0.73 deg (acetate) and -0.13 +- 0.98
# deg (glass), no shift resolved; sway within one bisection step (-1.6 %, -1.7 %, 0 %),
# heave the same; the rows 1.7x to 1.9x faster. At 0.4 the acetate angle had moved
# -4.1 +- 1.8 deg (reports/trade/cellulose_acetate/), so 0.3 is the step's end.
STANDARD_RAYLEIGH_FRACTION = 0.3

PRESETS = {
    # No preset tilts fast before the expected onset: the trade study (reports/trade/
    # glass_beads_fast_approach/) measured that a fast approach to 14 deg can step over a
    # slide just below its end (glass, standard, seed 0: 18.7 deg with it, 13.3 deg at the
    # test rate throughout; mean of 4 fillings 17.8 against 16.3), an unconservative bias.
    # The knob stays (trade --vary pretilt_until_deg=...).
    # Quick's searches start from the physical anchor (reports/trade/*_search/: acetate
    # and glass, 1.5x faster, each frequency within 1.5 % of quick's own sweep); standard
    # and reference keep the sweep, whose runs at the seed's frequencies give the report
    # its figures 5 and 7.
    "quick": Fidelity("quick", overlap_bound=0.008, dt_fraction=0.1, box_scale=None,
                      box_length_d=QUICK_BOX_LENGTH_D, tank_length_d=QUICK_TANK_LENGTH_D,
                      integrator="verlet", fillings=TILT_DEFAULT_FILLINGS, hw_implicit=True,
                      pretilt_rate_deg_per_s=0.0, pretilt_until_deg=0.0,
                      overlap_guard=0.05, search="anchored",
                      search_tolerance_hz=QUICK_SEARCH_TOLERANCE_HZ,
                      sway_pair_rel=QUICK_SWAY_PAIR_REL,
                      rayleigh_fraction=QUICK_RAYLEIGH_FRACTION),
    "standard": Fidelity("standard", overlap_bound=0.005, dt_fraction=0.1, box_scale=None,
                         box_length_d=STANDARD_BOX_LENGTH_D,
                         tank_length_d=STANDARD_TANK_LENGTH_D, integrator="verlet",
                         fillings=TILT_DEFAULT_FILLINGS, hw_implicit=True,
                         pretilt_rate_deg_per_s=0.0, pretilt_until_deg=0.0,
                         overlap_guard=0.02, rayleigh_fraction=STANDARD_RAYLEIGH_FRACTION),
    # The finest setting this machine affords for a whole assessment (about 4x standard's
    # steps): 2.5x stiffer contacts, half the time step, the test rate throughout. The real
    # modulus in the regulatory box (800x stiffer for acetate: a 29x smaller step, 10x the
    # particles) would take about 300x this: not offered.
    "reference": Fidelity("reference", overlap_bound=0.002, dt_fraction=0.05, box_scale=None,
                          box_length_d=STANDARD_BOX_LENGTH_D,
                          tank_length_d=STANDARD_TANK_LENGTH_D, integrator="verlet",
                          fillings=TILT_DEFAULT_FILLINGS, hw_implicit=True,
                          pretilt_rate_deg_per_s=0.0, pretilt_until_deg=0.0,
                          overlap_guard=0.02, rayleigh_fraction=0.1),
}
DEFAULT_PRESET = "standard"


def get_preset(name):
    """The preset called ``name``; ValueError naming the allowed ones otherwise."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"fidelity {name!r} is not a preset: choose one of "
                         f"{', '.join(PRESETS)}") from None


def stiffness_scale_for(material, overlap_bound, bed_height_m):
    """Stiffness scale s in (0, 1] so that the most loaded contact at the bottom of a bed
    ``bed_height_m`` [m] deep overlaps at most ``overlap_bound`` mean diameters.

    Load: the weight of the column of rows above, F = (H / (0.866 d)) m g [N], carried by
    one mean pair contact with k = (4/3) E* sqrt(R/2); static overlap xi = (F/k)^(2/3).
    In a settled 2D bed the mean contact overlaps about half of this and the largest
    (on a force chain) about three times (seen: bound 0.5 % d gave mean 0.28 %, largest
    1.5 % in the 192 x 64 mm box), so the bound sits well below the engine's guard.
    Returns 1.0 for ``overlap_bound`` None or when the real modulus already meets it.
    """
    if overlap_bound is None:
        return 1.0
    cc = material.contact_constants()
    d = cc.diameter_m
    rows = max(bed_height_m / (PACKING_ROW_HEIGHT * d), 1.0)
    load = rows * cc.mean_mass_kg * STANDARD_GRAVITY
    k_needed = load / (overlap_bound * d) ** 1.5
    return min(1.0, k_needed / cc.k_mean_n_per_m1p5)


def stiffness_scale_for_impact(material, mass_kg, speed_m_per_s, overlap_bound):
    """Stiffness scale s in (0, 1] so that a mass ``mass_kg`` [kg] landing at
    ``speed_m_per_s`` [m/s] on one mean contact overlaps at most ``overlap_bound`` mean
    diameters: elastic Hertz impact, xi_max = (5/4 M v^2 / k)^(2/5)."""
    cc = material.contact_constants()
    k_needed = 1.25 * mass_kg * speed_m_per_s ** 2 / (overlap_bound * cc.diameter_m) ** 2.5
    return min(1.0, k_needed / cc.k_mean_n_per_m1p5)
