"""Strongly damped contacts (issue 18): the automatic step resolves the viscous time scale
of the normal damping, and the stability limit of the tangential spring's damping, so that
every restitution the schema admits (0.05 to 1) is simulated as asked.

References: the two-body collision ODE solved by scipy (``contact_theory.collision``, no
engine code), and rigid-body mechanics of a sphere rolling on an incline."""
import math
from collections import namedtuple

import numpy as np
import pytest

from imsbc_tool.engine import Kinematics, Simulation, Walls
from imsbc_tool.engine.config import CS_IMPLICIT_STEP_GAIN
from imsbc_tool.engine.timestep import viscous_step_over_t
from imsbc_tool.experiments.collision import head_on_collision
from imsbc_tool.experiments.tilting_box import box_scene
from imsbc_tool.fidelity import PRESETS, get_preset
from imsbc_tool.material import load_material
from imsbc_tool.scenes import contact_model

GLASS = "materials/glass_beads.yaml"
G = 9.80665


@pytest.mark.parametrize("preset", list(PRESETS))
@pytest.mark.parametrize("integrator", ["verlet", "gear"])
@pytest.mark.parametrize("e", [0.05, 0.1, 0.2])
def test_damped_collisions_reproduce_the_ode_within_1_percent(e, integrator, preset):
    """Two mean glass beads with restitution e (at 1 m/s), softened as the preset softens
    them in the tilting box, collide head-on at 0.1, 1 and 3 m/s at the automatic step
    for that speed with the preset's step fractions: the restitution is within 1 % of the
    ODE solve of the same contact law at each speed."""
    fid = get_preset(preset)
    mat = load_material(GLASS).with_overrides(restitution=e)
    _, cc, _ = box_scene(mat, fid)
    for speed in (0.1, 1.0, 3.0):
        r = head_on_collision(mat, speed, stiffness_scale=cc.stiffness_scale,
                              integrator=integrator, dt_fraction=fid.dt_fraction,
                              rayleigh_fraction=fid.rayleigh_fraction)
        assert r.restitution == pytest.approx(r.restitution_reference, rel=0.01), (speed, r)


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
def test_without_the_viscous_bound_the_damping_is_under_resolved(integrator):
    """The negative control: at the step the Hertz, Rayleigh and stability bounds alone
    would give (what the engine used before), a collision at e = 0.1 misses the ODE's
    restitution by more than 1 % (Verlet: too much dissipation; Gear: energy gained)."""
    fid = get_preset("standard")
    mat = load_material(GLASS).with_overrides(restitution=0.1)
    _, cc, _ = box_scene(mat, fid)
    auto = head_on_collision(mat, 1.0, stiffness_scale=cc.stiffness_scale,
                             integrator=integrator, dt_fraction=fid.dt_fraction,
                             rayleigh_fraction=fid.rayleigh_fraction)
    # the bounds the engine had before (Hertz, Rayleigh, normal-damping stability at half
    # Verlet's explicit limit), from a probe Simulation of the same pair
    before = _probe(cc, 1.0, "verlet", fid).timestep.bounds_s
    assert before["viscous_resolution"] < min(before["hertz"], before["rayleigh"],
                                              before["normal_damping"])
    coarse = head_on_collision(mat, 1.0, stiffness_scale=cc.stiffness_scale,
                               integrator=integrator,
                               dt_s=min(before["hertz"], before["rayleigh"],
                                        before["normal_damping"]))
    assert abs(coarse.restitution / coarse.restitution_reference - 1.0) > 0.01
    assert abs(auto.restitution / auto.restitution_reference - 1.0) < 0.01


def _probe(cc, speed, integrator, fid):
    r = cc.mean_radius_m
    return Simulation([[-2 * r, 0.0], [2 * r, 0.0]], [r, r], cc.density_kg_per_m3,
                      contact_model(cc), gravity_m_per_s2=0.0, speed_m_per_s=speed,
                      integrator=integrator, dt_fraction=fid.dt_fraction,
                      rayleigh_fraction=fid.rayleigh_fraction)


def test_viscous_step_is_continuous_and_falls_with_damping():
    """The tabulated bound decreases with the damping y, joins its 1/y tail continuously
    beyond the table, and Gear's is never below Verlet's."""
    ys = np.geomspace(0.05, 40.0, 200)
    for integrator in ("verlet", "gear"):
        g = np.array([viscous_step_over_t(y, integrator) for y in ys])
        assert np.all(np.diff(g) <= 1e-15) and np.all(g > 0)
        assert np.max(np.abs(np.diff(np.log(g)))) < 0.1      # no jump between samples
    assert all(viscous_step_over_t(y, "gear") >= viscous_step_over_t(y, "verlet") for y in ys)


# --- the tangential spring's damping (Cundall-Strack): its explicit stability limit ------
# A sphere rolling down an incline (the floor y = 0 under gravity tilted by theta) is held
# by its tangential spring; the spring's damping gamma_t = (2/3) A k_t acts on the
# tangential mass m_t = m / 3.5 of a sphere on a plane (translation and spin), and an
# explicit step is stable only for dt < 2 m_t / gamma_t. Above it the friction force flips
# sign step by step (bounded by the Coulomb cap) while the mean stays right, which is how a
# strongly damped bed kept jittering instead of settling.

SphereContact = namedtuple("SphereContact", "mat cc radius m xi k_t gamma_t")


def _sphere_contact(e, gravity, theta_deg=0.0, friction=None):
    """A glass sphere (restitution e, stiffness scale 1e-3) at its static overlap on the
    floor y = 0 under ``gravity`` [m/s^2] tilted by theta: its SphereContact (material,
    contact constants, radius [m], m [kg], overlap xi [m], k_t [N/m], gamma_t [N s/m])."""
    over = {"restitution": e} if friction is None else {"restitution": e, "friction": friction}
    mat = load_material(GLASS).with_overrides(**over)
    cc = mat.contact_constants(1e-3)
    radius = 0.5 * mat.diameter_m
    m = mat.density_kg_per_m3 * 4.0 / 3.0 * math.pi * radius ** 3
    k = 4.0 / 3.0 * cc.e_star_pa * math.sqrt(radius)           # sphere-plane: R_eff = R
    xi = (m * gravity * math.cos(math.radians(theta_deg)) / k) ** (2.0 / 3.0)
    k_t = 8.0 * cc.g_star_pa * math.sqrt(radius * xi)
    return SphereContact(mat, cc, radius, m, xi, k_t, 2.0 / 3.0 * cc.damping_a_s * k_t)


def _sphere_on_plane(contact, gravity, kinematics=None, dt_s=None, cs_implicit=False,
                     v0=0.0):
    """The Simulation of the sphere of ``contact`` (:func:`_sphere_contact`) in the
    container motion ``kinematics`` (None: at rest), pushed along the floor at v0 [m/s]."""
    c = contact
    return Simulation(np.array([[0.0, c.radius - c.xi]]), np.array([c.radius]),
                      c.mat.density_kg_per_m3, contact_model(c.cc, cs_implicit=cs_implicit),
                      walls=Walls(planes=np.array([[0.0, 1.0, 0.0]])), kinematics=kinematics,
                      domain_m=(-1.0, -0.05, 1.0, 0.05), dt_s=dt_s,
                      gravity_m_per_s2=gravity, velocities_m_per_s=np.array([[v0, 0.0]]))


def _rolling(e, dt_s=None, theta_deg=2.0, gravity=100 * G, cs_implicit=False):
    """The sphere under a hundredfold gravity (a contact loaded like one deep in a bed, so
    that the limit lies well inside the step the contact duration allows)."""
    contact = _sphere_contact(e, gravity, theta_deg)
    m, gamma_t = contact.m, contact.gamma_t
    th = math.radians(theta_deg)
    kin = Kinematics(np.array([[0.0, th, 0.0, 0.0, 0.0, 0.0]]))
    sim = _sphere_on_plane(contact, gravity, kin, dt_s, cs_implicit)
    limit = 2.0 * (m / 3.5) / gamma_t
    sim.advance(max(int(0.0005 / sim.dt), 1))                   # past the start-up
    f = np.empty(100)
    for i in range(f.size):
        sim.advance(1)
        f[i] = sim.force[0, 0] + m * gravity * math.sin(th)     # friction, uphill +x
    ref = 2.0 / 7.0 * m * gravity * math.sin(th)                # rolling: (2/7) m g sin
    flips = int(np.sum(np.sign(f[1:]) != np.sign(f[:-1])))
    return sim, limit, f, ref, flips


def test_tangential_damping_is_stable_at_the_automatic_step():
    sim, limit, f, ref, flips = _rolling(0.1)
    assert sim.dt < limit
    assert flips == 0 and f.mean() == pytest.approx(ref, rel=1e-2)
    assert f.std() < 1e-2 * ref


def test_tangential_damping_chatters_above_its_explicit_limit():
    """The negative control: 1.5 times the limit for this contact's overlap chatters."""
    _, limit, _, _, _ = _rolling(0.1)
    sim, limit, f, ref, flips = _rolling(0.1, dt_s=1.5 * limit)
    assert flips > f.size // 4 and f.std() > ref


def test_semi_implicit_tangential_damping_is_stable_above_the_explicit_limit():
    """The same sphere at 1.5 times the explicit limit, its spring's damping taken
    semi-implicitly (``cs_implicit``): no chatter, the rolling friction (2/7) m g sin."""
    _, limit, _, _, _ = _rolling(0.1)
    sim, limit, f, ref, flips = _rolling(0.1, dt_s=1.5 * limit, cs_implicit=True)
    assert flips == 0 and f.mean() == pytest.approx(ref, rel=1e-2)
    assert f.std() < 1e-2 * ref


# A sphere resting on a plane (gravity 100 g along -y, static overlap) and pushed along it
# at v0: the slip s of its contact point (translation and spin, m_t = m / 3.5) obeys
# m_t s'' = -k_t s - gamma_t s' while the Coulomb cap is not reached (mu = 5 here), with
# k_t and gamma_t constant at the static overlap: a damped oscillator, s(0) = 0,
# s'(0) = v0, whose force on the sphere is F = m_t s''.

def _tangential_oscillation(e, x, cs_implicit, periods=3.0, gravity=100 * G):
    """(engine force, analytic force) [N] at the steps of dt = x m_t / gamma_t."""
    contact = _sphere_contact(e, gravity, friction=5.0)
    m, k_t, gamma_t = contact.m, contact.k_t, contact.gamma_t
    m_t = m / 3.5
    dt = x * m_t / gamma_t
    v0 = 1e-4
    sim = _sphere_on_plane(contact, gravity, dt_s=dt, cs_implicit=cs_implicit, v0=v0)
    w0 = math.sqrt(k_t / m_t)
    n = int(periods * 2.0 * math.pi / w0 / dt)
    force = np.empty(n)
    for i in range(n):
        sim.advance(1)
        force[i] = sim.force[0, 0]
    t = dt * np.arange(1, n + 1)
    l1, l2 = np.roots([1.0, gamma_t / m_t, w0 * w0])       # s = c (e^(l1 t) - e^(l2 t))
    c = v0 / (l1 - l2)
    exact = (m_t * c * (l1 * l1 * np.exp(l1 * t) - l2 * l2 * np.exp(l2 * t))).real
    return force, exact


def _rms_error(e, x, cs_implicit):
    force, exact = _tangential_oscillation(e, x, cs_implicit)
    return float(np.sqrt(np.mean((force - exact) ** 2) / np.mean(exact ** 2)))


@pytest.mark.parametrize("e", [0.2, 0.1, 0.05])
def test_semi_implicit_tangential_damping_at_its_bound_beats_the_explicit_at_its_own(e):
    """CS_IMPLICIT_STEP_GAIN: the semi-implicit damping at 1.4 times the explicit bound's
    step (gamma_t dt / m_t = 1.4, the bound's value at the guard overlap) follows the
    analytic oscillation more closely than the explicit form at its own bound (1.0), and
    the explicit form at 1.4 is worse than both. At a small step (0.05) both agree with
    the analytic force within 5 % RMS (the residue is the force's first step)."""
    assert CS_IMPLICIT_STEP_GAIN == 1.4
    explicit_at_bound = _rms_error(e, 1.0, False)
    implicit_at_bound = _rms_error(e, CS_IMPLICIT_STEP_GAIN, True)
    assert implicit_at_bound < 0.95 * explicit_at_bound
    assert _rms_error(e, CS_IMPLICIT_STEP_GAIN, False) > 1.3 * explicit_at_bound
    assert _rms_error(e, 0.05, False) < 0.05 and _rms_error(e, 0.05, True) < 0.05


def test_semi_implicit_tangential_damping_lifts_the_step_bound():
    """With the damping semi-implicit, the automatic step's tangential bound is
    CS_IMPLICIT_STEP_GAIN times the explicit one (Verlet; Gear keeps the explicit bound),
    and urea prills' standard tilting box (the preset's step fractions), bound by it,
    steps 1.4 times longer (the step set by the smallest of 400 drawn grains; the next
    bound, Rayleigh's, lies just above)."""
    mat = load_material("materials/urea_prills.yaml")
    fid = get_preset("standard")
    _, cc, _ = box_scene(mat, fid)
    radii = mat.sizes.draw_radii(np.random.default_rng(0), 400)
    spread = np.column_stack([4.0 * radii.max() * np.arange(radii.size), np.zeros(radii.size)])
    steps = {}
    for integrator in ("verlet", "gear"):
        for implicit in (False, True):
            sim = Simulation(spread, radii, cc.density_kg_per_m3,
                             contact_model(cc, cs_implicit=implicit), integrator=integrator,
                             dt_fraction=fid.dt_fraction,
                             rayleigh_fraction=fid.rayleigh_fraction)
            steps[integrator, implicit] = sim.timestep
    explicit, implicit = steps["verlet", False], steps["verlet", True]
    assert implicit.bounds_s["tangential_damping"] == pytest.approx(
        CS_IMPLICIT_STEP_GAIN * explicit.bounds_s["tangential_damping"], rel=1e-12)
    assert explicit.binding == "tangential_damping"
    assert implicit.dt_s == pytest.approx(CS_IMPLICIT_STEP_GAIN * explicit.dt_s, rel=1e-12)
    assert (steps["gear", True].bounds_s["tangential_damping"]
            == steps["gear", False].bounds_s["tangential_damping"])


def test_the_semi_implicit_setting_reaches_the_contact_law_and_keys_only_when_set():
    """Fidelity.cs_implicit reaches the tilting box's contact law and the trade knob; it
    is in Fidelity.todict() (results.json, checkpoint and trade-row keys) only when True,
    so the rows and checkpoints stored before it existed keep their keys."""
    import dataclasses
    from imsbc_tool.experiments import trade
    mat = load_material("materials/urea_prills.yaml")
    standard = get_preset("standard")
    assert not standard.cs_implicit and "cs_implicit" not in standard.todict()
    on = dataclasses.replace(standard, cs_implicit=True)
    assert on.todict()["cs_implicit"] is True
    assert box_scene(mat, on)[2].cs_implicit and not box_scene(mat, standard)[2].cs_implicit
    fid, _, _ = trade.realise(trade.knob_variant("cs_implicit", True, "standard"), mat, 0.3)
    assert fid.cs_implicit and dataclasses.replace(fid, name="standard",
                                                   cs_implicit=False) == standard
