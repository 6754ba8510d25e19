"""The per-contact body, written once: one touching contact's slip, laws, history and
force, for any partner (another particle, a wall particle or a plane wall).

The three partner loops of :mod:`.forces` compute their own geometry (the unit normal n
from the particle i to its partner, the overlap, the partner's velocity) and call
:func:`_touch`; it calls the laws of :mod:`.contact` and returns the force on i and the
two moment terms, which the loop adds to i (and, with the opposite sign where it says, to
a mobile partner j). A fixed partner (wall particle, plane) has zero velocity and spin.

Conventions (2D and 3D; 2D is the plane z = 0 with spins along z)
------------------------------------------------------------------
* n: unit vector from i to j; overlap xi = R_i + R_j - |r_j - r_i| > 0 [m] (for a plane,
  R_i minus the distance of i's centre from it).
* dv = v_j - v_i [m/s]; w_sum = R_i w_i + R_j w_j [m/s]; w_rel = w_i - w_j [rad/s].
* the velocity of j's contact point relative to i's is  v_c = dv - w_sum x n;
  xi_dot = -v_c . n;  the slip is its tangential part  u = v_c - (v_c . n) n.
  In 2D the tangential direction is t = z x n and u = u_t t, u_t = dv . t - w_sum.
* the force on i is  F_i = -f_n n + F_t  (F_t along u while sliding); j gets -F_i;
  the moments are  R_i n x F_t + M_r  on i and  R_j n x F_t - M_r  on j, M_r the rolling
  resistance, acting against the rolling part of w_rel (in 3D its component normal to n;
  the twist about n is not resisted).
* 3D history: the tangential spring s and the rolling spring M are lab-frame vectors kept
  in the current tangent plane: before each step they are projected onto the plane
  normal to the current n and rescaled to their previous length (as LAMMPS pair granular
  mindlin and LIGGGHTS do), so they turn with a pair that rolls or rotates rigidly.
  In 2D each is a scalar along t (respectively z), which turns with the pair by itself.

Returns (F_x, F_y, F_z, g_x, g_y, g_z, m_x, m_y, m_z): F_i, g = n x F_t and M_r
(2D: F_z = 0, g = (0, 0, f_t), M_r = (0, 0, m_r)).
"""
import math

from numba import njit

from .config import JIT_OPTIONS, SPRING_FRAME_TOL, TANG_CUNDALL_STRACK, TANG_HAFF_WERNER
from .contact import (_cap_scale, _clip1, _epsd, _haff_werner, _mindlin, _normal_force,
                      _roll_damping, _roll_stretch, _spring_reset, _spring_stretch)


@njit(**JIT_OPTIONS, inline="always")
def _touch(nd, nx, ny, nz, ov, dvx, dvy, dvz, wsx, wsy, wsz, wrx, wry, wrz, sre, inv_m_t,
           inv_i_roll, sx, sy, sz, ax, ay, az, law):
    """One touching contact (nd, a compile-time 2 or 3, picks the geometry).

    n (nx, ny, nz), ov = xi [m], dv [m/s], w_sum (wsx, wsy, wsz) [m/s], w_rel (wrx, wry,
    wrz) [rad/s] (2D: only the z components count), sre = sqrt(R_eff) [m^0.5],
    inv_m_t = 1/m_t [1/kg], inv_i_roll = 1/I_r [1/(kg m^2)], history row ``hist[row]``
    (updated in place), ``law`` = the tuple of :func:`.forces._law`.
    """
    if nd == 2:
        return _touch_2d(nx, ny, ov, dvx, dvy, wsz, wrz, sre, inv_m_t, inv_i_roll, sx, ax,
                         law)
    return _touch_3d(nx, ny, nz, ov, dvx, dvy, dvz, wsx, wsy, wsz, wrx, wry, wrz, sre,
                     inv_m_t, inv_i_roll, sx, sy, sz, ax, ay, az, law)


@njit(**JIT_OPTIONS, inline="always")
def _touch_2d(nx, ny, ov, dvx, dvy, w_sum, w_rel, sre, inv_m_t, inv_i_roll, s, m, law):
    k_pre, a_damp, mu, gamma_s, kt_ratio, mu_roll, roll_damp, dt, tang, rolling, \
        hw_imp, h_t, h_r, cs_imp = law
    u_t = -dvx * ny + dvy * nx - w_sum
    f_n, k, sq = _normal_force(ov, -(dvx * nx + dvy * ny), sre, k_pre, a_damp)
    cap = mu * f_n
    f_t = 0.0
    if tang == TANG_HAFF_WERNER:
        f_t = _haff_werner(abs(u_t), cap, gamma_s, dt, inv_m_t, hw_imp)
        if u_t < 0.0:
            f_t = -f_t
    elif tang == TANG_CUNDALL_STRACK:
        k_t, gamma_t = _mindlin(k, sq, a_damp, kt_ratio, dt, inv_m_t, cs_imp)
        s, f_t = _spring_stretch(s, u_t, k_t, gamma_t, dt)
        if abs(f_t) > cap:
            f_t = _clip1(f_t, cap)
            s = _spring_reset(f_t, u_t, k_t, gamma_t)
    m_r = 0.0
    if rolling:
        k_r, cap_r = _epsd(k, sq, sre, mu_roll, f_n)
        m = _roll_stretch(m, w_rel, k_r, dt)
        if abs(m) >= cap_r:
            m = _clip1(m, cap_r)
            m_r = m
        else:
            m_r = m - _roll_damping(k_r, inv_i_roll, roll_damp) * w_rel
    return (-f_n * nx - f_t * ny, -f_n * ny + f_t * nx, 0.0, 0.0, 0.0, f_t, 0.0, 0.0, m_r,
            s, 0.0, 0.0, m, 0.0, 0.0)


@njit(**JIT_OPTIONS, inline="always")
def _tangent_plane(sx, sy, sz, nx, ny, nz):
    """The 3-vector s projected onto the plane normal to n and rescaled to its previous
    length. Left as it is while its component along n is below SPRING_FRAME_TOL of its
    length (as LAMMPS does, with the same 1e-10): a contact at rest skips the division
    and the square root, and the small normal part is removed once it has grown."""
    s2 = sx * sx + sy * sy + sz * sz
    sn = sx * nx + sy * ny + sz * nz
    if sn * sn <= SPRING_FRAME_TOL * SPRING_FRAME_TOL * s2:
        return sx, sy, sz
    px = sx - sn * nx
    py = sy - sn * ny
    pz = sz - sn * nz
    p2 = px * px + py * py + pz * pz
    if not p2 > 0.0:
        return 0.0, 0.0, 0.0
    x = sn * sn / p2                   # |s| / |p| = sqrt(1 + x)
    if x < 1e-4:                       # a small turn (the usual case): the series, to 1e-13
        scale = 1.0 + x * (0.5 - 0.125 * x)
    else:
        scale = math.sqrt(1.0 + x)
    return px * scale, py * scale, pz * scale


@njit(**JIT_OPTIONS, inline="always")
def _touch_3d(nx, ny, nz, ov, dvx, dvy, dvz, wsx, wsy, wsz, wrx, wry, wrz, sre, inv_m_t,
              inv_i_roll, sx, sy, sz, ax, ay, az, law):
    k_pre, a_damp, mu, gamma_s, kt_ratio, mu_roll, roll_damp, dt, tang, rolling, \
        hw_imp, h_t, h_r, cs_imp = law
    # contact-point velocity v_c = dv - w_sum x n, its normal and tangential parts
    vx = dvx - (wsy * nz - wsz * ny)
    vy = dvy - (wsz * nx - wsx * nz)
    vz = dvz - (wsx * ny - wsy * nx)
    vn = vx * nx + vy * ny + vz * nz
    ux = vx - vn * nx
    uy = vy - vn * ny
    uz = vz - vn * nz
    f_n, k, sq = _normal_force(ov, -vn, sre, k_pre, a_damp)
    cap = mu * f_n
    tx = 0.0
    ty = 0.0
    tz = 0.0
    if tang == TANG_HAFF_WERNER:
        speed = math.sqrt(ux * ux + uy * uy + uz * uz)
        if speed > 0.0:
            scale = _haff_werner(speed, cap, gamma_s, dt, inv_m_t, hw_imp) / speed
            tx = scale * ux
            ty = scale * uy
            tz = scale * uz
    elif tang == TANG_CUNDALL_STRACK:
        sx, sy, sz = _tangent_plane(sx, sy, sz, nx, ny, nz)
        k_t, gamma_t = _mindlin(k, sq, a_damp, kt_ratio, dt, inv_m_t, cs_imp)
        sx, tx = _spring_stretch(sx, ux, k_t, gamma_t, dt)
        sy, ty = _spring_stretch(sy, uy, k_t, gamma_t, dt)
        sz, tz = _spring_stretch(sz, uz, k_t, gamma_t, dt)
        mag2 = tx * tx + ty * ty + tz * tz
        if mag2 > cap * cap:
            scale = _cap_scale(math.sqrt(mag2), cap)
            tx *= scale
            ty *= scale
            tz *= scale
            sx = _spring_reset(tx, ux, k_t, gamma_t)
            sy = _spring_reset(ty, uy, k_t, gamma_t)
            sz = _spring_reset(tz, uz, k_t, gamma_t)
    mx = 0.0
    my = 0.0
    mz = 0.0
    if rolling:
        wn = wrx * nx + wry * ny + wrz * nz          # twist about n: not resisted
        rx = wrx - wn * nx
        ry = wry - wn * ny
        rz = wrz - wn * nz
        ax, ay, az = _tangent_plane(ax, ay, az, nx, ny, nz)
        k_r, cap_r = _epsd(k, sq, sre, mu_roll, f_n)
        ax = _roll_stretch(ax, rx, k_r, dt)
        ay = _roll_stretch(ay, ry, k_r, dt)
        az = _roll_stretch(az, rz, k_r, dt)
        mag2 = ax * ax + ay * ay + az * az
        if mag2 >= cap_r * cap_r:
            scale = _cap_scale(math.sqrt(mag2), cap_r)
            ax *= scale
            ay *= scale
            az *= scale
            mx = ax
            my = ay
            mz = az
        else:
            c_r = _roll_damping(k_r, inv_i_roll, roll_damp)
            mx = ax - c_r * rx
            my = ay - c_r * ry
            mz = az - c_r * rz
    return (-f_n * nx + tx, -f_n * ny + ty, -f_n * nz + tz,
            ny * tz - nz * ty, nz * tx - nx * tz, nx * ty - ny * tx, mx, my, mz,
            sx, sy, sz, ax, ay, az)
