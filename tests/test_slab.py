"""The 3D tilting box as a periodic slab: its walls, its pour and its filling, checked
against geometry (spacings, holes, clearances) and an independent packing fraction."""
import math

import numpy as np
import pytest

from imsbc_tool.scenes.box import Box, Slab

D = 3e-3


def min_image(dz, period):
    return dz - period * np.round(dz / period)


def nearest_centre(points, centres, period):
    """Distance [m] from each point (p, 3) to the nearest centre (c, 3), periodic in z."""
    d = points[:, None, :] - centres[None, :, :]
    d[..., 2] = min_image(d[..., 2], period)
    return np.sqrt((d ** 2).sum(axis=2)).min(axis=1)


@pytest.fixture(scope="module")
def slab():
    return Box.regulatory(0.08, D).extruded(4.3 * D)


def test_slab_walls_repeat_the_section_in_an_even_number_of_layers(slab):
    walls = slab.walls()
    pos, r = walls.particle_positions_m, walls.particle_radii_m
    z = np.unique(pos[:, 2])
    assert len(z) % 2 == 0 and len(z) >= 2
    spacing = np.diff(np.concatenate([z, [z[0] + slab.depth_m]]))   # the seam included
    assert np.allclose(spacing, slab.depth_m / len(z), rtol=1e-12, atol=0)
    assert spacing.max() <= math.sqrt(3) / 2 * D * (1 + 1e-12)
    assert pos[:, 2].min() >= 0 and pos[:, 2].max() < slab.depth_m
    # every layer holds the 2D box's cross-section or the same rows moved along
    section = Box(slab.length_m, slab.height_m, D).walls().particle_positions_m
    assert np.allclose(pos[pos[:, 2] == z[0], :2], section)
    per_layer = [np.sum(pos[:, 2] == zk) for zk in z]
    assert len(pos) == sum(per_layer) and per_layer[0] == len(section)
    assert np.all(r == D / 2) and pos.shape[1] == 3


def test_slab_walls_have_no_gap_and_no_double_row(slab):
    """Each wall particle's nearest neighbour (across the seam too) is at most one wall
    diameter away and never closer than half of one; no sphere of the smallest diameter
    the size draw gives (0.25 d) fits through the floor or an end wall: every point of the
    plane through their centres is within (1/2 + 1/8) d of a wall centre."""
    walls = slab.walls().particle_positions_m
    d = walls[:, None, :] - walls[None, :, :]
    d[..., 2] = min_image(d[..., 2], slab.depth_m)
    dist = np.sqrt((d ** 2).sum(axis=2))
    np.fill_diagonal(dist, np.inf)
    nearest = dist.min(axis=1)
    assert nearest.max() <= D * (1 + 1e-9) and nearest.min() >= 0.5 * D
    r = D / 2
    g = np.linspace(0.0, 1.0, 61)
    xs, zs = np.meshgrid(g * slab.length_m, g * slab.depth_m)
    floor = np.column_stack([xs.ravel(), np.full(xs.size, -r), zs.ravel()])
    ys, zs = np.meshgrid(g * slab.height_m, g * slab.depth_m)
    end = np.column_stack([np.full(ys.size, -r), ys.ravel(), zs.ravel()])
    for plane in (floor, end, end + [slab.length_m + 2 * r, 0, 0]):
        assert nearest_centre(plane, walls, slab.depth_m).max() < (0.5 + 0.125) * D


def test_square_grid_at_one_diameter_would_leak():
    """The hole criterion of the test above is not vacuous: a square grid of wall
    particles one diameter apart leaves a point 0.707 d from every centre."""
    g = np.arange(8) * D
    xs, zs = np.meshgrid(g, g)
    grid = np.column_stack([xs.ravel(), np.zeros(xs.size), zs.ravel()])
    hole = np.array([[3.5 * D, 0.0, 3.5 * D]])
    assert nearest_centre(hole, grid, 100.0)[0] > (0.5 + 0.125) * D


def test_slab_domain_is_one_period_and_2d_box_is_unchanged(slab):
    x0, y0, z0, x1, y1, z1 = slab.domain(0.01)
    assert (x0, y0, x1, y1) == Box(slab.length_m, slab.height_m, D).domain(0.01)
    assert (z0, z1) == (0.0, slab.depth_m)
    assert slab.period_z_m == slab.depth_m and Box.regulatory(0.08, D).period_z_m is None


@pytest.mark.parametrize("depth", [0.0, 1.9 * D, float("nan"), -1.0])
def test_slab_rejects_a_bad_depth(depth):
    with pytest.raises(ValueError, match="Slab.depth_m"):
        Slab(0.05, 0.02, D, depth_m=depth)


def separations(p, r, period):
    """Centre distances over contact distances (n, n), minimum image along z; and the
    raw |dz| (n, n)."""
    d = p[:, None, :] - p[None, :, :]
    raw = np.abs(d[..., 2]).copy()
    d[..., 2] = min_image(d[..., 2], period)
    sep = np.sqrt((d ** 2).sum(axis=2)) / (r[:, None] + r[None, :])
    np.fill_diagonal(sep, np.inf)
    return sep, raw


@pytest.mark.parametrize("spread", [0.0, 0.05, 0.3])
def test_deposit_lattice_in_3d_lays_every_sphere_clear_across_the_seam(spread):
    """The 3D pour's lattice: no two spheres within (1 + gap) of touching, measured to the
    nearest periodic image; spheres do lie close across the seam (so the image is what
    kept them clear); every sphere inside the box and the period; and the lattice not
    much taller than the bed: the top sphere less than 1.5 bed heights above the top of
    the same spheres at the 3D random close packing 0.64."""
    from imsbc_tool.scenes.packing import deposit_lattice, draw_radii
    width, period = 32 * D, 4 * D
    rng = np.random.default_rng(4)
    r = draw_radii(rng, 1000, D, spread)
    p = deposit_lattice(r, 0.0, width, 0.0, rng=rng, gap=0.02, depth_m=period)
    assert p.shape == (1000, 3)
    sep, raw = separations(p, r, period)
    assert sep.min() >= 1.02 * (1 - 1e-12)
    across = raw > 0.5 * period
    assert np.sum(across & (sep < 1.1)) > 50
    assert (p[:, 0] - r).min() > 0 and (p[:, 0] + r).max() < width and (p[:, 1] - r).min() > 0
    assert p[:, 2].min() >= 0 and p[:, 2].max() < period
    packed_height = (4 / 3 * np.pi * r ** 3).sum() / 0.64 / (width * period)
    assert (p[:, 1] + r).max() < 2.5 * packed_height


def test_deposit_lattice_rejects_a_depth_that_meets_two_images():
    from imsbc_tool.scenes.packing import deposit_lattice
    r = np.full(10, D / 2)
    with pytest.raises(ValueError, match="depth_m = 0.005"):
        deposit_lattice(r, 0.0, 10 * D, 0.0, depth_m=0.005)


@pytest.fixture(scope="module")
def glass():
    from imsbc_tool.material import load_material
    return load_material("materials/glass_beads.yaml")


@pytest.fixture(scope="module")
def filled(glass):
    """The quick preset's slab, 4 d deep, filled by the Code's procedure (seed 0)."""
    from imsbc_tool.fidelity import get_preset, stiffness_scale_for
    from imsbc_tool.scenes import material_contact
    from imsbc_tool.scenes.packing import fill_box
    quick = get_preset("quick")
    slab = Box.regulatory(quick.box_scale_for(glass.diameter_m), glass.diameter_m).extruded(4 * glass.diameter_m)
    cc, model = material_contact(glass, stiffness_scale_for(glass, quick.overlap_bound,
                                                            slab.height_m), hw_implicit=True)
    packing = fill_box(slab, glass.sizes, cc.density_kg_per_m3, model,
                       np.random.default_rng(0), **quick.engine_options())
    return slab, cc, packing


def test_fill_box_fills_a_slab_to_the_brim(filled):
    """The slab's filling: 3D positions inside the box and the period, struck off (no
    centre above the brim, but for the settling after the strike-off lifting one by a
    little: 0.1 d), settled (mean kinetic energy under 1e-4 m g d), and no two
    spheres overlapping by more than the engine's guard."""
    from imsbc_tool.constants import STANDARD_GRAVITY
    slab, cc, packing = filled
    p, r = packing.positions_m, packing.radii_m
    assert p.shape == (len(r), 3) and packing.struck_off > 0
    assert p[:, 0].min() > 0 and p[:, 0].max() < slab.length_m
    assert p[:, 1].min() > 0 and p[:, 1].max() <= slab.height_m + 0.1 * cc.diameter_m
    assert p[:, 2].min() >= 0 and p[:, 2].max() < slab.depth_m
    assert packing.ke_per_particle_j < 1e-4 * cc.mean_mass_kg * STANDARD_GRAVITY * cc.diameter_m
    sep, _ = separations(p, r, slab.depth_m)
    assert sep.min() > 1 - 0.05


def test_slab_at_rest_has_the_random_close_packing_of_spheres(filled):
    """The settled slab's packing fraction, measured by Monte Carlo (the fraction of random
    points of the bed's interior, 1.5 d from the floor, the end walls and the surface,
    that lie inside a sphere, periodic along z), is that of a random packing of
    near-monodisperse spheres: between random loose packing (0.55, Onoda & Liniger 1990)
    and random close packing (0.64, Scott & Kilgour 1969) with a little margin, 0.66."""
    slab, cc, packing = filled
    p, r = packing.positions_m, packing.radii_m
    d = cc.diameter_m
    rng = np.random.default_rng(1)
    lo = np.array([1.5 * d, 1.5 * d, 0.0])
    hi = np.array([slab.length_m - 1.5 * d, slab.height_m - 1.5 * d, slab.depth_m])
    pts = lo + (hi - lo) * rng.uniform(size=(20000, 3))
    inside = np.zeros(len(pts), bool)
    for chunk in np.array_split(np.arange(len(pts)), 20):
        q = pts[chunk, None, :] - p[None, :, :]
        q[..., 2] = min_image(q[..., 2], slab.depth_m)
        inside[chunk] = ((q ** 2).sum(axis=2) < r[None, :] ** 2).any(axis=1)
    phi = inside.mean()            # standard error about 0.0035
    assert 0.55 < phi < 0.66, phi


def test_presets_stay_2d_and_a_slab_keeps_every_other_number():
    import dataclasses
    from imsbc_tool.fidelity import DEFAULT_DEPTH_D, PRESETS
    for preset in PRESETS.values():
        assert (preset.dimension, preset.depth_d) == (2, 0.0)
        slab = preset.in_3d()
        assert (slab.dimension, slab.depth_d) == (3, DEFAULT_DEPTH_D)
        assert dataclasses.replace(slab, dimension=2, depth_d=0.0) == preset
        assert preset.in_3d(6.5).todict()["depth_d"] == 6.5


@pytest.mark.parametrize("field, value, allowed", [
    ("dimension", 1, "2 or 3"), ("dimension", "3", "2 or 3"),
    ("depth_d", 4.0, "must be 0"),                      # with dimension 2
    ("depth_d", 2.0, ">= 3"), ("depth_d", float("inf"), ">= 3"), ("depth_d", "4", ">= 3")])
def test_fidelity_rejects_a_bad_dimension_or_depth(field, value, allowed):
    import dataclasses
    from imsbc_tool.fidelity import get_preset
    quick = get_preset("quick")
    base = quick.in_3d() if field == "depth_d" and allowed != "must be 0" else quick
    with pytest.raises(ValueError, match=f"Fidelity.{field} = {value!r}.*{allowed}"):
        dataclasses.replace(base, **{field: value})


def test_box_scene_in_3d_is_a_slab_of_depth_d_diameters(glass):
    from imsbc_tool.experiments.tilting_box import box_scene
    from imsbc_tool.fidelity import get_preset
    quick = get_preset("quick")
    box2, cc2, _ = box_scene(glass, quick)
    slab, cc3, _ = box_scene(glass, quick.in_3d(5.0))
    assert isinstance(slab, Slab) and not isinstance(box2, Slab)
    assert slab.depth_m == pytest.approx(5.0 * glass.diameter_m, rel=1e-12)
    assert (slab.length_m, slab.height_m) == (box2.length_m, box2.height_m)
    assert cc3 == cc2          # the softening follows the bed height in both
    # a wide size spread has larger particles: 3 d is then too shallow for the engine
    with pytest.raises(ValueError, match="depth_d = 3.0: .* more than 4.3 mean diameters"):
        box_scene(glass.with_overrides(diameter_rel_std=0.3), quick.in_3d(3.0))


@pytest.mark.physics
def test_a_small_slab_fills_tilts_and_slides(glass):
    """A small slab (box scale 0.08, 3 d deep, about 300 spheres) fills, tilts at 5 deg/s
    and slides at a sensible angle; every value is finite, the snapshots are the front
    view, and the bed's mass centre along the depth (unwrapped positions) stays inside
    the period and moves by less than half a diameter: nothing pushes a periodic bed
    along z."""
    import dataclasses
    from imsbc_tool.experiments.tilting_box import run_filling
    from imsbc_tool.fidelity import get_preset
    small = dataclasses.replace(get_preset("quick"), box_scale=0.08).in_3d(3.0)
    f = run_filling(glass, small, 5.0, seed=0)
    assert f.onset_angle_deg is not None and 0.0 < f.onset_angle_deg <= 60.0
    for name, col in f.trace.items():
        assert np.all(np.isfinite(col)), name
    for name in ("positions_m", "speed_m_per_s", "wall_positions_m"):
        assert np.all(np.isfinite(f.snapshots[name])), name
    assert f.snapshots["positions_m"].shape == (3, f.particles, 2)
    period = 3.0 * glass.diameter_m
    z = f.trace["com_z_m"]
    assert 0.0 < z.min() and z.max() < period
    assert z.max() - z.min() < 0.5 * glass.diameter_m
