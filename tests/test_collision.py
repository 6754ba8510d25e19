"""VALIDATION.md cases 1 and 2: the engine's head-on collision against an ODE solve
written here, independently of imsbc_tool.contact_theory, and the Hertz closed form."""

import pytest
from scipy.integrate import solve_ivp

from imsbc_tool.experiments.collision import head_on_collision
from imsbc_tool.material import load_material

ACETATE = "materials/cellulose_acetate.yaml"
GLASS = "materials/glass_beads.yaml"


def ode_restitution(k, m_eff, a_damp, v):
    """e of xi'' = -(k/m_eff)(xi^1.5 + A xi^0.5 xi'), force clipped at 0 (Radau, here)."""
    rho = k / m_eff

    def rhs(_t, s):
        xi, xd = s
        f = max(xi, 0.0) ** 0.5 * (max(xi, 0.0) + a_damp * xd)
        return [xd, -rho * max(f, 0.0)]

    def force_zero(_t, s):
        return s[0] + a_damp * s[1]
    force_zero.terminal, force_zero.direction = True, -1
    t_scale = (m_eff / k) ** 0.4 * v ** -0.2
    sol = solve_ivp(rhs, (0.0, 10 * t_scale), [1e-30, v], method="Radau", rtol=1e-10,
                    atol=[1e-18, 1e-14], events=force_zero)
    return -sol.y_events[0][0][1] / v


def mean_pair(material, scale=1.0):
    cc = material.contact_constants(scale)
    return cc, cc.k_mean_n_per_m1p5, cc.m_eff_mean_kg


@pytest.mark.parametrize("speed", [0.01, 0.03, 0.1, 0.3, 1.0, 3.0])
@pytest.mark.parametrize("path", [ACETATE, GLASS])
def test_restitution_curve_matches_ode(path, speed):
    material = load_material(path)
    cc, k, m_eff = mean_pair(material)
    e_ref = ode_restitution(k, m_eff, cc.damping_a_s, speed)
    r = head_on_collision(material, speed)
    assert r.restitution == pytest.approx(e_ref, rel=5e-3)


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
@pytest.mark.parametrize("scale", [1.0, 1e-3])
def test_damping_constant_reproduces_e_at_reference_speed(integrator, scale):
    material = load_material(ACETATE)
    r = head_on_collision(material, material.restitution_speed_m_per_s,
                          stiffness_scale=scale, integrator=integrator)
    assert r.restitution == pytest.approx(material.restitution, rel=2e-3)


@pytest.mark.parametrize("speed", [0.05, 1.0, 3.0])
def test_elastic_contact_duration_is_hertz(speed):
    material = load_material(GLASS).with_overrides(restitution=1.0)
    cc, k, m_eff = mean_pair(material)
    assert cc.damping_a_s == 0.0
    t_hertz = 3.2181 * (m_eff / k) ** 0.4 * speed ** -0.2
    # the same in the E*, R_eff form of VALIDATION.md
    r_eff = cc.mean_radius_m / 2
    assert t_hertz == pytest.approx(2.868 * (m_eff ** 2 / (r_eff * cc.e_star_pa ** 2 * speed)) ** 0.2,
                                    rel=1e-3)
    r = head_on_collision(material, speed)
    assert r.contact_time_s == pytest.approx(t_hertz, rel=1e-2)
    assert r.restitution == pytest.approx(1.0, abs=1e-3)
    xi_max = (1.25 * m_eff * speed ** 2 / k) ** 0.4     # energy balance, elastic
    assert r.max_overlap_m == pytest.approx(xi_max, rel=1e-2)


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
@pytest.mark.parametrize("speed", [0.03, 1.0])
def test_collision_in_chunks_is_the_collision_step_by_step(monkeypatch, integrator, speed):
    """Inside the contact the collision advances CHUNK_STEPS steps at a time and steps the
    chunk in which the contact ends again one step at a time: the same restitution,
    contact time, largest overlap and step count as advancing one step per call
    (CHUNK_STEPS = 1), at soft contacts where a contact lasts thousands of steps."""
    from imsbc_tool.experiments import collision
    material = load_material(ACETATE)
    chunked = head_on_collision(material, speed, stiffness_scale=0.01, integrator=integrator)
    monkeypatch.setattr(collision, "CHUNK_STEPS", 1)
    single = head_on_collision(material, speed, stiffness_scale=0.01, integrator=integrator)
    assert chunked.steps == single.steps > 600     # the contact spans several chunks
    for key in ("restitution", "contact_time_s", "max_overlap_m"):
        assert getattr(chunked, key) == pytest.approx(getattr(single, key), rel=1e-9), key
