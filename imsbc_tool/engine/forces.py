"""Force and torque evaluation: body force of the container frame plus all contacts.

Container frame (DESIGN.md): the container's lab-frame motion is a roll angle theta(t)
about the z axis through the container-frame origin (in 3D, z is the depth, the tilt
axis) and a pivot acceleration a_P(t) = (a_Px, a_Py, 0). In the container frame a particle
at r with velocity v feels, besides contact forces,
    a = R(theta)^T (g - a_P) - theta'' z x r - theta' z x (theta' z x r) - 2 theta' z x v,
g = (0, -g, 0), and its spin w (relative to the container, in its coordinates) obeys
    J dw/dt = T - J theta'' z - J theta' z x w,
the last term because the frame turns a spin vector that is not along z (it vanishes in
2D, where spins are along z). z x (x, y, z) = (-y, x, 0) and z x (z x r) = -(x, y, 0):
the frame terms of the force have no z component, in 2D and 3D alike.

Contacts: three partner loops (mobile particles through the half list, wall particles,
plane walls), each computing its own geometry and calling the per-contact body
:func:`.touch._touch`, which holds the laws. In 3D the mobile pairs are read in two
passes: the touching pairs of the list first (:func:`_touching_pairs`), then the laws
over those alone. Along a periodic z the pair separation is the minimum image.
"""
import math

import numpy as np
from numba import njit

from .config import (F_CS_IMPLICIT, F_H_R, F_H_T, F_HW_IMPLICIT, F_ROLLING, F_ROTATING,
                     F_TANGENTIAL, P_A, P_DT, P_E_STAR, P_G_STAR, P_GAMMA_S, P_GRAVITY, P_MU,
                     P_MU_ROLL, P_ROLL_DAMP, SPHERE_TANGENTIAL_MASS_FACTOR, ST_OK, ST_PLANE,
                     JIT_OPTIONS)
from .touch import _touch


@njit(**JIT_OPTIONS)
def _frame(kin, t):
    """Container kinematics at time t [s] by linear interpolation in the uniform table
    ``kin`` (rows: t, theta [rad], theta' [rad/s], theta'' [rad/s^2], a_Px, a_Py [m/s^2]);
    held constant outside the table. Returns (theta, theta', theta'', a_Px, a_Py)."""
    k = kin.shape[0]
    if k == 1 or t <= kin[0, 0]:
        return kin[0, 1], kin[0, 2], kin[0, 3], kin[0, 4], kin[0, 5]
    if t >= kin[k - 1, 0]:
        return kin[k - 1, 1], kin[k - 1, 2], kin[k - 1, 3], kin[k - 1, 4], kin[k - 1, 5]
    s = (t - kin[0, 0]) / (kin[1, 0] - kin[0, 0])
    i = min(int(s), k - 2)
    f = s - i
    return ((1 - f) * kin[i, 1] + f * kin[i + 1, 1], (1 - f) * kin[i, 2] + f * kin[i + 1, 2],
            (1 - f) * kin[i, 3] + f * kin[i + 1, 3], (1 - f) * kin[i, 4] + f * kin[i + 1, 4],
            (1 - f) * kin[i, 5] + f * kin[i + 1, 5])


@njit(**JIT_OPTIONS)
def _body_accel(kin, t, gravity):
    """(b_x, b_y, theta', theta'') with b = R(theta)^T (g - a_P) [m/s^2], g = (0, -gravity)
    (b_z = 0)."""
    th, thd, thdd, apx, apy = _frame(kin, t)
    gx = -apx
    gy = -gravity - apy
    c = math.cos(th)
    s = math.sin(th)
    return c * gx + s * gy, -s * gx + c * gy, thd, thdd


@njit(**JIT_OPTIONS, inline="always")
def _min_image(d, period):
    """Separation d [m] along an axis of the given period [m] (0: not periodic) reduced to
    the nearest image; positions are wrapped at every list build, so one shift suffices."""
    if period > 0.0:
        if d > 0.5 * period:
            d -= period
        elif d < -0.5 * period:
            d += period
    return d


@njit(**JIT_OPTIONS, inline="always")
def _law(prm, flg):
    """The contact laws' constants as one tuple, in the order :func:`.touch._touch` reads:
    ((4/3) E*, A, mu, gamma_s, 6 G*/E*, mu_r, eta_r, dt, tangential, rolling,
    hw_implicit, first tangential history column, first rolling history column,
    cs_implicit)."""
    return (4.0 / 3.0 * prm[P_E_STAR], prm[P_A], prm[P_MU], prm[P_GAMMA_S],
            6.0 * prm[P_G_STAR] / prm[P_E_STAR], prm[P_MU_ROLL], prm[P_ROLL_DAMP], prm[P_DT],
            flg[F_TANGENTIAL], flg[F_ROLLING], flg[F_HW_IMPLICIT], flg[F_H_T], flg[F_H_R],
            flg[F_CS_IMPLICIT])


@njit(**JIT_OPTIONS)
def _touching_pairs(P, L, B):
    """The first of the two passes over the half list (3D): for each particle i, the list
    slots p of its pairs whose spheres touch (|r_j - r_i| < R_i + R_j, the minimum image
    along a periodic z) in ``L.pp_touch[L.pp_touch_start[i]:L.pp_touch_start[i + 1]]``,
    in list order, with their separation r_j - r_i [m] and its square [m^2] in the same
    rows of ``L.pp_touch_d``; the history of the pairs that do not touch is cleared.
    Branch-free in the pair loop (each pair is written, the count advanced only when it
    touches): which pairs touch is the unpredictable part of a contact search."""
    nd = len(B.lo)
    pos, rad, active = P.pos, P.rad, P.active
    pp_start, pp_j, pp_hist = L.pp_start, L.pp_j, L.pp_hist
    touch_start, touch_p, touch_d = L.pp_touch_start, L.pp_touch, L.pp_touch_d
    period_z = B.period[nd - 1] if nd == 3 else 0.0
    nh = pp_hist.shape[1]
    k = 0
    for i in range(pos.shape[0]):
        touch_start[i] = k
        if not active[i]:
            continue
        xi_ = pos[i, 0]
        yi_ = pos[i, 1]
        zi_ = pos[i, 2] if nd == 3 else 0.0
        ri = rad[i]
        for q in range(pp_start[i], pp_start[i + 1]):
            p = np.uint64(q)
            j = np.uint64(pp_j[p])
            dx = pos[j, 0] - xi_
            dy = pos[j, 1] - yi_
            dz = _min_image(pos[j, 2] - zi_, period_z) if nd == 3 else 0.0
            d2 = dx * dx + dy * dy + dz * dz
            rs = ri + rad[j]
            touching = d2 < rs * rs
            touch_p[k] = q
            touch_d[k, 0] = dx
            touch_d[k, 1] = dy
            touch_d[k, 2] = dz
            touch_d[k, 3] = d2
            keep = 1.0 if touching else 0.0
            for hh in range(nh):
                pp_hist[p, hh] *= keep
            k += 1 if touching else 0
    touch_start[pos.shape[0]] = k


@njit(**JIT_OPTIONS)
def _compute_forces(t, P, L, W, M, B):
    """Fill ``P.force`` (n, nd) [N] and ``P.torque`` (n or 0, ns) [N m] at time t [s].

    Bundles as in :mod:`.bundles`: P particles, L lists (springs advanced in place), W
    walls, M model, B box. Plane q is the row (normal, c) of ``W.planes``: the particle
    side is normal . r > c [m]. Returns (status, largest overlap / pair diameter, number
    of touching contacts); ST_PLANE when a centre is on a plane's far side.
    """
    nd = len(B.lo)
    ns = 1 if nd == 2 else 3
    pos, vel, spin, force, torque = P.pos, P.vel, P.spin, P.force, P.torque
    rad, mass, inv_m, inertia, active = P.rad, P.mass, P.inv_m, P.inertia, P.active
    pp_start, pp_j, pp_hist, pp_sre = L.pp_start, L.pp_j, L.pp_hist, L.pp_sre
    pw_start, pw_j, pw_hist, pw_sre = L.pw_start, L.pw_j, L.pw_hist, L.pw_sre
    pl_start, pl_q, pl_hist = L.pl_start, L.pl_q, L.pl_hist
    wall_pos, wall_rad, planes = W.pos, W.rad, W.planes
    prm, flg = M.prm, M.flg
    n = pos.shape[0]
    rolling = flg[F_ROLLING]
    has_spin = spin.shape[0] > 0
    law = _law(prm, flg)
    h_t = flg[F_H_T]
    h_r = flg[F_H_R]
    ut0 = np.uint64(max(h_t, 0))    # the history columns as unsigned indices
    ut1 = ut0 + np.uint64(1)
    ut2 = ut0 + np.uint64(2)
    ur0 = np.uint64(max(h_r, 0))
    ur1 = ur0 + np.uint64(1)
    ur2 = ur0 + np.uint64(2)
    period_z = B.period[nd - 1] if nd == 3 else 0.0
    bx, by, thd, thdd = _body_accel(M.kin, t, prm[P_GRAVITY])
    rotating = flg[F_ROTATING] != 0
    for i in range(n):
        ax = bx
        ay = by
        if rotating:
            x = pos[i, 0]
            y = pos[i, 1]
            ax += thdd * y + thd * thd * x + 2.0 * thd * vel[i, 1]
            ay += -thdd * x + thd * thd * y - 2.0 * thd * vel[i, 0]
        force[i, 0] = mass[i] * ax
        force[i, 1] = mass[i] * ay
        if nd == 3:
            force[i, 2] = 0.0
        if has_spin:
            if nd == 3:      # - J theta' z x w: the frame turns a spin that is not along z
                torque[i, 0] = 0.0
                torque[i, 1] = 0.0
                if rotating:
                    torque[i, 0] = inertia[i] * thd * spin[i, 1]
                    torque[i, 1] = -inertia[i] * thd * spin[i, 0]
            torque[i, ns - 1] = -inertia[i] * thdd
    max_ov = 0.0           # largest overlap / pair diameter
    contacts = 0
    touch_start, touch_p, touch_d = L.pp_touch_start, L.pp_touch, L.pp_touch_d
    if nd == 3:
        _touching_pairs(P, L, B)
    nh = pp_hist.shape[1]
    n_pl = planes.shape[0]
    for i in range(n):
        if not active[i]:
            continue
        xi_ = pos[i, 0]
        yi_ = pos[i, 1]
        zi_ = pos[i, 2] if nd == 3 else 0.0
        vxi = vel[i, 0]
        vyi = vel[i, 1]
        vzi = vel[i, 2] if nd == 3 else 0.0
        ri = rad[i]
        wix = 0.0
        wiy = 0.0
        wiz = 0.0
        if has_spin:
            wiz = spin[i, ns - 1]
            if nd == 3:
                wix = spin[i, 0]
                wiy = spin[i, 1]
        im_i = inv_m[i]
        iroll_i = 1.0 / (inertia[i] + mass[i] * ri * ri) if rolling else 0.0
        fxi = 0.0
        fyi = 0.0
        fzi = 0.0
        tix = 0.0
        tiy = 0.0
        tiz = 0.0
        # --- mobile partners (half list): j gets the opposite force. In 3D the touching
        # pairs of i (found by _touching_pairs), so that this loop over contacts runs
        # without the unpredictable "touching?" branch (the 3D benchmark's step 1.2x
        # faster); in 2D, where a contact costs less, i's listed pairs (two passes made
        # the 2D step 1.4x slower) ---
        first, last = ((touch_start[i], touch_start[i + 1]) if nd == 3 else
                       (pp_start[i], pp_start[i + 1]))
        for q in range(first, last):
            if nd == 3:
                p = np.uint64(touch_p[q])     # unsigned indices: no negative-index wraparound
                j = np.uint64(pp_j[p])
                dx = touch_d[q, 0]
                dy = touch_d[q, 1]
                dz = touch_d[q, 2]
                d2 = touch_d[q, 3]
                rj = rad[j]
                rs = ri + rj
            else:
                p = np.uint64(q)
                j = np.uint64(pp_j[p])
                dx = pos[j, 0] - xi_
                dy = pos[j, 1] - yi_
                dz = 0.0
                rj = rad[j]
                rs = ri + rj
                d2 = dx * dx + dy * dy
                if d2 >= rs * rs:
                    for hh in range(nh):        # read before writing: usually already clear
                        if pp_hist[p, hh] != 0.0:
                            pp_hist[p, hh] = 0.0
                    continue
            d = math.sqrt(d2)
            inv_d = 1.0 / d
            nx_ = dx * inv_d
            ny_ = dy * inv_d
            nz_ = dz * inv_d
            ov = rs - d
            if ov > max_ov * rs:
                max_ov = ov / rs
            contacts += 1
            wjx = 0.0
            wjy = 0.0
            wjz = 0.0
            if has_spin:
                wjz = spin[j, ns - 1]
                if nd == 3:
                    wjx = spin[j, 0]
                    wjy = spin[j, 1]
            dvx = vel[j, 0] - vxi
            dvy = vel[j, 1] - vyi
            dvz = (vel[j, 2] - vzi) if nd == 3 else 0.0
            wsx = wix * ri + wjx * rj
            wsy = wiy * ri + wjy * rj
            wsz = wiz * ri + wjz * rj
            sx = sy = sz = ax = ay = az = 0.0
            if h_t >= 0:
                sx = pp_hist[p, ut0]
                if nd == 3:
                    sy = pp_hist[p, ut1]
                    sz = pp_hist[p, ut2]
            if h_r >= 0:
                ax = pp_hist[p, ur0]
                if nd == 3:
                    ay = pp_hist[p, ur1]
                    az = pp_hist[p, ur2]
            iroll = iroll_i + 1.0 / (inertia[j] + mass[j] * rj * rj) if rolling else 0.0
            fx, fy, fz, gx, gy, gz, mx, my, mz, sx, sy, sz, ax, ay, az = _touch(
                nd, nx_, ny_, nz_, ov, dvx, dvy, dvz, wsx, wsy, wsz, wix - wjx, wiy - wjy,
                wiz - wjz, pp_sre[p], SPHERE_TANGENTIAL_MASS_FACTOR * (im_i + inv_m[j]),
                iroll, sx, sy, sz, ax, ay, az, law)
            if h_t >= 0:
                pp_hist[p, ut0] = sx
                if nd == 3:
                    pp_hist[p, ut1] = sy
                    pp_hist[p, ut2] = sz
            if h_r >= 0:
                pp_hist[p, ur0] = ax
                if nd == 3:
                    pp_hist[p, ur1] = ay
                    pp_hist[p, ur2] = az
            fxi += fx
            fyi += fy
            force[j, 0] -= fx
            force[j, 1] -= fy
            if nd == 3:
                fzi += fz
                force[j, 2] -= fz
            if has_spin:
                tiz += ri * gz + mz
                torque[j, ns - 1] += rj * gz - mz
                if nd == 3:
                    tix += ri * gx + mx
                    tiy += ri * gy + my
                    torque[j, 0] += rj * gx - mx
                    torque[j, 1] += rj * gy - my
        # --- wall particles (fixed, infinite mass) ---
        for p in range(pw_start[i], pw_start[i + 1]):
            j = pw_j[p]
            dx = wall_pos[j, 0] - xi_
            dy = wall_pos[j, 1] - yi_
            dz = _min_image(wall_pos[j, 2] - zi_, period_z) if nd == 3 else 0.0
            rs = ri + wall_rad[j]
            d2 = dx * dx + dy * dy
            if nd == 3:
                d2 += dz * dz
            if d2 >= rs * rs:
                for hh in range(nh):
                    pw_hist[p, hh] = 0.0
                continue
            d = math.sqrt(d2)
            inv_d = 1.0 / d
            ov = rs - d
            if ov > max_ov * 2.0 * ri:
                max_ov = ov / (2.0 * ri)
            contacts += 1
            sx = sy = sz = ax = ay = az = 0.0
            if h_t >= 0:
                sx = pw_hist[p, h_t]
                if nd == 3:
                    sy = pw_hist[p, h_t + 1]
                    sz = pw_hist[p, h_t + 2]
            if h_r >= 0:
                ax = pw_hist[p, h_r]
                if nd == 3:
                    ay = pw_hist[p, h_r + 1]
                    az = pw_hist[p, h_r + 2]
            fx, fy, fz, gx, gy, gz, mx, my, mz, sx, sy, sz, ax, ay, az = _touch(
                nd, dx * inv_d, dy * inv_d, dz * inv_d, ov, -vxi, -vyi, -vzi, wix * ri,
                wiy * ri, wiz * ri, wix, wiy, wiz, pw_sre[p],
                SPHERE_TANGENTIAL_MASS_FACTOR * im_i, iroll_i, sx, sy, sz, ax, ay, az, law)
            if h_t >= 0:
                pw_hist[p, h_t] = sx
                if nd == 3:
                    pw_hist[p, h_t + 1] = sy
                    pw_hist[p, h_t + 2] = sz
            if h_r >= 0:
                pw_hist[p, h_r] = ax
                if nd == 3:
                    pw_hist[p, h_r + 1] = ay
                    pw_hist[p, h_r + 2] = az
            fxi += fx
            fyi += fy
            fzi += fz
            if has_spin:
                tiz += ri * gz + mz
                tix += ri * gx + mx
                tiy += ri * gy + my
        # --- plane walls near i: the partner is the plane, n points from i into it ---
        for s in range(pl_start[i], pl_start[i + 1]):
            q = pl_q[s]
            dist = planes[q, 0] * xi_ + planes[q, 1] * yi_
            if nd == 3:
                dist += planes[q, 2] * zi_
            dist -= planes[q, nd]
            slot = i * n_pl + q
            if dist >= ri:
                for hh in range(nh):
                    pl_hist[slot, hh] = 0.0
                continue
            if dist <= 0.0:
                return ST_PLANE, max_ov, contacts
            ov = ri - dist
            if ov > max_ov * 2.0 * ri:
                max_ov = ov / (2.0 * ri)
            contacts += 1
            sx = sy = sz = ax = ay = az = 0.0
            if h_t >= 0:
                sx = pl_hist[slot, h_t]
                if nd == 3:
                    sy = pl_hist[slot, h_t + 1]
                    sz = pl_hist[slot, h_t + 2]
            if h_r >= 0:
                ax = pl_hist[slot, h_r]
                if nd == 3:
                    ay = pl_hist[slot, h_r + 1]
                    az = pl_hist[slot, h_r + 2]
            fx, fy, fz, gx, gy, gz, mx, my, mz, sx, sy, sz, ax, ay, az = _touch(
                nd, -planes[q, 0], -planes[q, 1], -planes[q, 2] if nd == 3 else 0.0, ov,
                -vxi, -vyi, -vzi, wix * ri, wiy * ri, wiz * ri, wix, wiy, wiz,
                math.sqrt(ri), SPHERE_TANGENTIAL_MASS_FACTOR * im_i, iroll_i, sx, sy, sz,
                ax, ay, az, law)
            if h_t >= 0:
                pl_hist[slot, h_t] = sx
                if nd == 3:
                    pl_hist[slot, h_t + 1] = sy
                    pl_hist[slot, h_t + 2] = sz
            if h_r >= 0:
                pl_hist[slot, h_r] = ax
                if nd == 3:
                    pl_hist[slot, h_r + 1] = ay
                    pl_hist[slot, h_r + 2] = az
            fxi += fx
            fyi += fy
            fzi += fz
            if has_spin:
                tiz += ri * gz + mz
                tix += ri * gx + mx
                tiy += ri * gy + my
        force[i, 0] += fxi
        force[i, 1] += fyi
        if nd == 3:
            force[i, 2] += fzi
        if has_spin:
            torque[i, ns - 1] += tiz
            if nd == 3:
                torque[i, 0] += tix
                torque[i, 1] += tiy
    for i in range(n):
        if not active[i]:
            for k in range(nd):
                force[i, k] = 0.0
    return ST_OK, max_ov, contacts
