"""Contact laws: each law once, as small scalar functions of one contact's overlap and
relative motion, shared by 2D and 3D.

The per-contact body (:mod:`.touch`) turns positions and velocities into the quantities
below and the results back into force and torque vectors; the neighbour loops
(:mod:`.forces`) hold no formula at all. The laws are linear in the tangential and the
rolling vectors except for their Coulomb caps, so a law acts on one component at a time
(a 2D contact has one tangential component, along t = z x n, a 3D contact three, in the
lab frame) and a cap acts on the vector's length.

Normal force, viscoelastic Hertz (Brilliantov et al. 1996, Phys. Rev. E 53:5382,
doi:10.1103/PhysRevE.53.5382, in the form of Poeschel & Schwager 2005 eq. 2.14, *without*
the extra factor 3/2 some papers put on the damping term), overlap xi > 0 [m],
xi_dot = d xi / dt [m/s]:
    f_n = max(0, k (xi^(3/2) + A xi^(1/2) xi_dot)),   k = (4/3) E* sqrt(R_eff).
Tangential force, Haff & Werner 1986 (Powder Technol. 48:239), u the slip velocity of the
contact point [m/s]:
    F_t = min(gamma_s |u|, mu f_n) u / |u|;
  optionally semi-implicit: gamma_s -> gamma_s / (1 + gamma_s dt / m_t), which removes the
  explicit stability limit dt < 2 m_t / gamma_s at the price of a weaker viscous branch.
Tangential force, Cundall & Strack 1979 (Geotechnique 29:47) with a Mindlin stiffness,
spring s [m] (the contact's history):
    s += u dt;  k_t = 8 G* sqrt(R_eff xi);  F_t = k_t s + gamma_t u,
    gamma_t = (2/3) A k_t (the normal law's relaxation time A/1.5 applied to k_t);
    |F_t| <= mu f_n, and when capped F_t -> mu f_n F_t / |F_t| and the spring is reset so
    that k_t s + gamma_t u = F_t;
  optionally semi-implicit damping: gamma_t -> gamma_t / (1 + gamma_t dt / m_t), as for
  Haff-Werner (the damping force taken at the slip after the step, -gamma_t u_new with
  u_new = u - dt gamma_t u_new / m_t), which removes the explicit limit
  dt < 2 m_t / gamma_t; the damping is then weaker by that factor (1 + gamma_t dt / m_t).
Rolling resistance, elastic-plastic spring-dashpot (EPSD, Ai et al. 2011, Powder Technol.
206:269, doi:10.1016/j.powtec.2010.09.030), rolling spring M [N m], relative rolling
angular velocity w_r [rad/s]:
    k_r = 2.25 k_n mu_r^2 R_eff^2 (k_n = 1.5 k sqrt(xi), the Hertz tangent stiffness),
    M -= k_r w_r dt,  |M| <= mu_r R_eff f_n (the spring is capped),
    M_r = M, less the damping eta_r 2 sqrt(I_r k_r) w_r while the spring is below its cap.
"""
import math

from numba import njit

from .config import JIT_OPTIONS


@njit(**JIT_OPTIONS, inline="always")
def _normal_force(xi, xi_dot, sqrt_r_eff, k_pre, a_damp):
    """Hertz-Brilliantov normal force: xi [m] > 0, xi_dot [m/s], sqrt(R_eff) [m^0.5],
    k_pre = (4/3) E* [Pa], A [s]. Returns (f_n [N] >= 0, k [N/m^1.5], sqrt(xi))."""
    sq = math.sqrt(xi)
    k = k_pre * sqrt_r_eff
    f_n = k * sq * (xi + a_damp * xi_dot)
    if f_n < 0.0:
        f_n = 0.0
    return f_n, k, sq


@njit(**JIT_OPTIONS, inline="always")
def _semi_implicit(gamma, dt, inv_m_t):
    """A tangential damping coefficient gamma [N s/m] in its semi-implicit form for the
    step dt [s] and 1/m_t [1/kg]: gamma / (1 + gamma dt / m_t), the damping force taken
    at the slip after the step (both tangential laws use it)."""
    return gamma / (1.0 + gamma * dt * inv_m_t)


@njit(**JIT_OPTIONS, inline="always")
def _haff_werner(speed, cap, gamma_s, dt, inv_m_t, implicit):
    """Haff-Werner tangential force magnitude [N] at slip speed |u| [m/s] >= 0, Coulomb
    cap mu f_n [N], gamma_s [N s/m]; inv_m_t = 1/m_t [1/kg], the inverse tangential
    effective mass (translation and spin of both bodies), for the semi-implicit form."""
    g = gamma_s
    if implicit:
        g = _semi_implicit(gamma_s, dt, inv_m_t)
    f = g * speed
    if f > cap:
        f = cap
    return f


@njit(**JIT_OPTIONS, inline="always")
def _mindlin(k, sq, a_damp, kt_ratio, dt, inv_m_t, implicit):
    """Cundall-Strack spring constants: (k_t [N/m], gamma_t [N s/m]) from the normal
    stiffness k [N/m^1.5], sqrt(xi), A [s] and kt_ratio = 6 G*/E*, so that
    k_t = 8 G* sqrt(R_eff xi) = kt_ratio k sqrt(xi); with ``implicit``, gamma_t in its
    semi-implicit form for the step dt [s] and 1/m_t [1/kg]."""
    k_t = kt_ratio * k * sq
    gamma_t = 0.6666666666666666 * a_damp * k_t
    if implicit:
        gamma_t = _semi_implicit(gamma_t, dt, inv_m_t)
    return k_t, gamma_t


@njit(**JIT_OPTIONS, inline="always")
def _spring_stretch(s, u, k_t, gamma_t, dt):
    """One component of the Cundall-Strack step: the spring s [m] stretched by the slip
    u [m/s] over dt [s], and the trial force k_t s + gamma_t u [N]."""
    s = s + u * dt
    return s, k_t * s + gamma_t * u


@njit(**JIT_OPTIONS, inline="always")
def _spring_reset(f, u, k_t, gamma_t):
    """One component of the spring of a sliding Cundall-Strack contact, whose force F_t
    has been capped to mu f_n: the spring that gives it, s = (F_t - gamma_t u) / k_t."""
    return (f - gamma_t * u) / k_t if k_t > 0.0 else 0.0


@njit(**JIT_OPTIONS, inline="always")
def _epsd(k, sq, sqrt_r_eff, mu_roll, f_n):
    """EPSD rolling spring: (k_r [N m/rad], cap mu_r R_eff f_n [N m])."""
    r_eff = sqrt_r_eff * sqrt_r_eff
    k_r = 2.25 * (1.5 * k * sq) * mu_roll * mu_roll * r_eff * r_eff
    return k_r, mu_roll * r_eff * f_n


@njit(**JIT_OPTIONS, inline="always")
def _roll_stretch(m, w_roll, k_r, dt):
    """One component of the EPSD step: M -= k_r w_r dt [N m]."""
    return m - k_r * w_roll * dt


@njit(**JIT_OPTIONS, inline="always")
def _roll_damping(k_r, inv_i_roll, roll_damp):
    """EPSD damping coefficient eta_r 2 sqrt(I_r k_r) [N m s] (below the cap only)."""
    return roll_damp * 2.0 * math.sqrt(k_r / inv_i_roll)


@njit(**JIT_OPTIONS, inline="always")
def _cap_scale(mag, cap):
    """The factor cap / mag that rescales a vector of length mag to the length cap of its
    Coulomb (or rolling) cap (0 for a zero vector)."""
    return cap / mag if mag > 0.0 else 0.0


@njit(**JIT_OPTIONS, inline="always")
def _clip1(x, cap):
    """A one-component vector (2D) x rescaled to length cap: +-cap with the sign of x."""
    return cap if x > 0.0 else -cap
