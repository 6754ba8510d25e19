"""Automatic time step: the smallest of the Hertz contact time, a Rayleigh bound and the
explicit stability limits of every viscous term, each as a stated fraction.

Hertz contact duration of an elastic head-on impact at speed v (VALIDATION.md case 2;
Poeschel & Schwager 2005 eq. 3.29):
    t_c = 3.2181 (m_eff / k)^(2/5) v^(-1/5),   k = (4/3) E* sqrt(R_eff).
Rayleigh time (common DEM practice, e.g. Li et al. 2005, Powder Technol. 160:219):
    t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766),   G = Y / (2 (1 + nu)).
Explicit viscous limit: a damping coefficient gamma on an effective mass m is stable for
dt < 2 m / gamma; the normal law's gamma_n = k A sqrt(xi) is taken at the guard overlap,
Haff-Werner's gamma_s and Cundall-Strack's tangential damping gamma_t = (2/3) A k_t,
k_t = 8 G* sqrt(R_eff xi) (at the guard overlap), act on m_t = m_eff / 3.5 (translation and
spin of both spheres); taken semi-implicitly, the Haff-Werner branch has no bound and the
Cundall-Strack damping an accuracy bound of CS_IMPLICIT_STEP_GAIN times the explicit one.
Viscous resolution: stability is not accuracy. A step near the viscous time m / gamma
under-resolves the damping (velocity Verlet sees the half-step velocity, a first-order lag)
and a strongly damped collision loses too much energy (restitution 0.05 came out 28 %
low at dt = m_eff / gamma_n). The error depends on y = A rho^(2/5) v^(1/5) and dt / T
alone (rho = k / m_eff, T = rho^(-2/5) v^(-1/5), the Hertz contact time is 3.2181 T), so
the largest dt / T that keeps the head-on restitution of two mean particles at the
characteristic speed within 0.8 % of the ODE solve was measured for each integrator
(``benchmarks/viscous_step.py``; :data:`config.VISCOUS_STEP_TABLE`) and bounds dt.
"""
import math
from dataclasses import dataclass

import numpy as np

from ..constants import HERTZ_DURATION_CONSTANT
from .config import (CS_IMPLICIT_STEP_GAIN, RAYLEIGH_FRACTION, SPHERE_TANGENTIAL_MASS_FACTOR,
                     VISCOUS_SAFETY_BY_INTEGRATOR, VISCOUS_STEP_TABLE)


def hertz_contact_time_s(k_n_per_m1p5, m_eff_kg, speed_m_per_s):
    """Elastic Hertz contact duration [s] for stiffness k [N/m^1.5], m_eff [kg], v [m/s]."""
    return HERTZ_DURATION_CONSTANT * (m_eff_kg / k_n_per_m1p5) ** 0.4 * speed_m_per_s ** -0.2


def shortest_contact_time_s(e_star_pa, density_kg_per_m3, radius_min_m, speed_m_per_s):
    """Hertz contact time [s] of the smallest particles at ``speed_m_per_s``: the shorter of
    a pair of them (m_eff = m/2, R_eff = R/2) and one against a wall (m_eff = m, R_eff = R)."""
    r = radius_min_m
    m = density_kg_per_m3 * 4.0 / 3.0 * math.pi * r ** 3
    return min(hertz_contact_time_s(4.0 / 3.0 * e_star_pa * math.sqrt(r_eff), m_eff,
                                    speed_m_per_s) for m_eff, r_eff in ((m / 2, r / 2), (m, r)))


_TABLE = np.array(VISCOUS_STEP_TABLE)[::-1]          # y increasing
_TABLE_COLUMN = {"verlet": 1, "gear": 2}


def viscous_step_over_t(y, integrator):
    """Largest dt / T resolving the normal damping of a collision with dimensionless
    damping y = A rho^(2/5) v^(1/5) [-] (restitution within 0.8 % of the ODE solve), for
    ``integrator`` 'verlet' or 'gear': log-log interpolation in :data:`config.VISCOUS_STEP_TABLE`,
    constant below its smallest y (weak damping: the Hertz bound governs there) and
    falling as 1 / y above its largest (y dt / T is nearly constant for strong damping)."""
    g = _TABLE[:, _TABLE_COLUMN[integrator]]
    ys = _TABLE[:, 0]
    if y <= ys[0]:
        return float(g[0])
    if y >= ys[-1]:
        return float(g[-1] * ys[-1] / y)
    return float(np.exp(np.interp(math.log(y), np.log(ys), np.log(g))))


@dataclass(frozen=True)
class TimeStep:
    """The chosen step and every bound it was chosen from [s]."""
    dt_s: float
    binding: str               # name of the bound that set dt
    contact_time_s: float      # t_c of the smallest pair at the characteristic speed
    bounds_s: dict             # name -> bound [s], already multiplied by its fraction


def choose_timestep(*, e_star_pa, young_modulus_pa, poisson_ratio, density_kg_per_m3,
                    radius_min_m, damping_a_s, speed_m_per_s, fraction,
                    overlap_max_over_d, rayleigh_fraction=RAYLEIGH_FRACTION, shear_damping_n_s_per_m=None,
                    shear_damping_explicit=True, radius_mean_m=None, integrator="verlet",
                    g_star_pa=None, tangential_damping_implicit=False):
    """Automatic dt [s] for the smallest particle (radius_min_m) at the characteristic
    impact speed [m/s]; ``fraction`` multiplies the Hertz contact time and
    ``rayleigh_fraction`` the Rayleigh time. The viscous resolution bound is taken for two
    particles of ``radius_mean_m`` [m] (default: radius_min_m) colliding at that speed with
    ``integrator``; ``g_star_pa`` (Mindlin G* [Pa], Cundall-Strack only) adds the
    stability bound of the tangential spring's damping, or, with that damping taken
    semi-implicitly (``tangential_damping_implicit``, Verlet),
    :data:`config.CS_IMPLICIT_STEP_GAIN` times it (an accuracy bound: the semi-implicit
    damping adds no stability limit of its own)."""
    if integrator not in VISCOUS_SAFETY_BY_INTEGRATOR:
        raise ValueError(f"integrator must be one of {sorted(VISCOUS_SAFETY_BY_INTEGRATOR)}, "
                         f"got {integrator!r}")
    safety = VISCOUS_SAFETY_BY_INTEGRATOR[integrator]
    for name, value in (("dt fraction", fraction), ("Rayleigh fraction", rayleigh_fraction)):
        if not (value > 0 and math.isfinite(value)):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    r = radius_min_m
    m = density_kg_per_m3 * 4.0 / 3.0 * math.pi * r ** 3
    t_c = shortest_contact_time_s(e_star_pa, density_kg_per_m3, r, speed_m_per_s)
    bounds = {"hertz": fraction * t_c}
    shear_modulus = young_modulus_pa / (2.0 * (1.0 + poisson_ratio))
    t_r = math.pi * r * math.sqrt(density_kg_per_m3 / shear_modulus) / (
        0.1631 * poisson_ratio + 0.8766)
    bounds["rayleigh"] = rayleigh_fraction * t_r
    if damping_a_s > 0:
        xi = overlap_max_over_d * 2.0 * r
        gamma_n = 4.0 / 3.0 * e_star_pa * math.sqrt(r / 2.0) * damping_a_s * math.sqrt(xi)
        bounds["normal_damping"] = safety * 2.0 * (m / 2.0) / gamma_n
        if g_star_pa:
            gamma_t = 2.0 / 3.0 * damping_a_s * 8.0 * g_star_pa * math.sqrt(r / 2.0 * xi)
            # measured for velocity Verlet only; Gear keeps the explicit bound
            gain = (CS_IMPLICIT_STEP_GAIN if tangential_damping_implicit
                    and integrator == "verlet" else 1.0)
            bounds["tangential_damping"] = (gain * safety * 2.0 * (m / 2.0)
                                            / SPHERE_TANGENTIAL_MASS_FACTOR / gamma_t)
        r_mean = radius_min_m if radius_mean_m is None else radius_mean_m
        m_mean = density_kg_per_m3 * 4.0 / 3.0 * math.pi * r_mean ** 3
        rho = 4.0 / 3.0 * e_star_pa * math.sqrt(r_mean / 2.0) / (m_mean / 2.0)
        y = damping_a_s * rho ** 0.4 * speed_m_per_s ** 0.2
        bounds["viscous_resolution"] = (viscous_step_over_t(y, integrator)
                                        * rho ** -0.4 * speed_m_per_s ** -0.2)
    if shear_damping_n_s_per_m and shear_damping_explicit:
        bounds["shear_damping"] = (safety * 2.0 * (m / 2.0 / SPHERE_TANGENTIAL_MASS_FACTOR)
                                   / shear_damping_n_s_per_m)
    binding = min(bounds, key=bounds.get)
    return TimeStep(dt_s=bounds[binding], binding=binding, contact_time_s=t_c,
                    bounds_s=bounds)
