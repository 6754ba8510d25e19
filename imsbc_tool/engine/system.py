"""The public face of the engine: :class:`Simulation` owns the arrays, checks shapes and
units, and calls the numba drivers in chunks, returning observables per chunk.

The engine knows particles, walls, forces and time; nothing of IMSBC and no Material.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from . import config as C
from .bundles import Box, GearState, Lists, Model, Particles, Scratch, WallSet
from .forces import _compute_forces
from .integrators import _advance_gear, _advance_verlet, _rebuild, empty_gear_state
from .kinematics import Kinematics
from .neighbors import bin_walls, grid_cells
from .timestep import choose_timestep, shortest_contact_time_s


class EngineError(RuntimeError):
    """A numerical failure: says what failed and what to change. ``kind`` names the
    guard that stopped the run (:data:`config.FAILURE_KINDS`), so that a caller can add
    the advice of its own layer (a command-line flag, say)."""

    def __init__(self, message, kind="numerical"):
        super().__init__(message)
        self.kind = kind

    def __reduce__(self):          # keep the kind across processes
        return (EngineError, (str(self), self.kind))


@dataclass(frozen=True)
class ContactModel:
    """Contact constants of one material, SI units (all particles and walls share it).

    e_star_pa: effective modulus E* [Pa]; young_modulus_pa, poisson_ratio: for the Rayleigh
    bound; damping_a_s: viscoelastic A [s]; friction: mu [-]; tangential: 'haff_werner',
    'cundall_strack' or 'none'; shear_damping_n_s_per_m: Haff-Werner gamma_s [N s/m];
    g_star_pa: Mindlin G* [Pa]; rolling_friction: mu_r [-]; hw_implicit: semi-implicit
    Haff-Werner viscous branch; cs_implicit: semi-implicit Cundall-Strack tangential
    damping (both lift their explicit step bound; see :mod:`.contact`).
    """
    e_star_pa: float
    young_modulus_pa: float
    poisson_ratio: float
    damping_a_s: float
    friction: float
    tangential: str
    g_star_pa: float
    shear_damping_n_s_per_m: float = 0.0
    rolling_friction: float = 0.0
    hw_implicit: bool = False
    cs_implicit: bool = False

    def effective_tangential(self) -> str:
        """The tangential law actually needed: 'none' when friction is zero."""
        return "none" if self.friction == 0.0 else self.tangential


@dataclass(frozen=True)
class Walls:
    """Fixed walls in the container frame: wall particles (W, nd) [m] with radii (W) [m],
    and plane walls (P, nd + 1), rows (n_x, n_y, c) in 2D and (n_x, n_y, n_z, c) in 3D,
    with the particles on the side n . r > c [m] (n need not be of unit length). Empty
    arrays of any shape mean none."""
    particle_positions_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    particle_radii_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    planes: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))


def _f64(a, shape_tail, name):
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.size == 0 and a.shape[:1] == (0,):
        return np.zeros((0,) + shape_tail)
    if a.ndim != 1 + len(shape_tail) or a.shape[1:] != shape_tail:
        raise ValueError(f"{name} must have shape (n, {', '.join(map(str, shape_tail))}), "
                         f"got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a


class Simulation:
    """A soft-sphere DEM run in the container frame, in 2D or 3D.

    The dimension nd is that of ``positions_m``: (n, 2) is the plane (spheres constrained
    to it, one spin about z each), (n, 3) is space (spins and torques are 3-vectors);
    ``dimension``, when given, must agree. radii_m (n) [m]; density_kg_per_m3;
    contact: :class:`ContactModel`; walls: :class:`Walls` (wall particles (W, nd), planes
    (P, nd + 1)); domain_m = (xmin, ymin, xmax, ymax) in 2D, (xmin, ymin, zmin, xmax,
    ymax, zmax) in 3D [m]: particles leaving it are removed (escape='remove') or stop the
    run (escape='error'); velocities_m_per_s (n, nd) [m/s] and spins_rad_per_s ((n) in 2D,
    (n, 3) in 3D) [rad/s] the initial motion (spins only for a model that has them);
    period_z_m (3D only): the depth z is periodic with this period
    [m] (the domain's z range is then one period: [zmin, zmin + period), [0, period) by
    default; particles and wall particles are wrapped into it and the mass centre uses
    unwrapped positions, see :meth:`unwrapped_positions`); kinematics: the container
    motion (rotation about z, default at rest); integrator 'verlet' or 'gear'; dt_s fixes
    the step, else it is ``dt_fraction`` of the Hertz contact time (and at most
    ``rayleigh_fraction`` of the Rayleigh time) at ``speed_m_per_s`` (default: the larger
    of sqrt(g d) and the container's peak speed), capped by the other bounds of
    :func:`.timestep.choose_timestep`.

    State (container frame, SI): pos, vel, force (n, nd); spin, angle, torque (n) in 2D,
    (n, 3) in 3D, empty without friction and rolling resistance (in 3D ``angle`` is the
    integrated rotation vector); rad, mass, inv_m, inertia (n); active (n) uint8; t [s];
    image (n) int64, the periods each particle was wrapped by along a periodic z.
    """

    def __init__(self, positions_m, radii_m, density_kg_per_m3, contact, walls=None,
                 domain_m=None, kinematics=None, integrator="verlet", dt_s=None,
                 dt_fraction=C.DEFAULT_DT_FRACTION, rayleigh_fraction=C.RAYLEIGH_FRACTION,
                 speed_m_per_s=None,
                 skin_over_d=C.DEFAULT_SKIN_OVER_D, overlap_max=C.DEFAULT_OVERLAP_MAX,
                 escape="remove", velocities_m_per_s=None, gravity_m_per_s2=C.STANDARD_GRAVITY,
                 period_z_m=None, dimension=None, spins_rad_per_s=None):
        raw = np.asarray(positions_m, dtype=np.float64)
        nd = raw.shape[1] if raw.ndim == 2 else 0
        if nd not in (2, 3):
            raise ValueError(f"positions_m must have shape (n, 2) or (n, 3), got {raw.shape}")
        if dimension is not None and dimension != nd:
            raise ValueError(f"dimension={dimension!r} but positions_m has shape {raw.shape}")
        self.dimension = nd
        pos = _f64(raw, (nd,), "positions_m").copy()
        n = pos.shape[0]
        rad = np.ascontiguousarray(radii_m, dtype=np.float64).copy()
        if rad.shape != (n,) or n == 0 or not np.all(rad > 0):
            raise ValueError(f"radii_m must be {n} positive numbers (one per particle)")
        walls = walls or Walls()
        self.wall_pos = _f64(walls.particle_positions_m, (nd,), "wall particle positions").copy()
        self.wall_rad = np.ascontiguousarray(walls.particle_radii_m, dtype=np.float64)
        if self.wall_rad.shape != (self.wall_pos.shape[0],):
            raise ValueError("wall particles need one radius each")
        self.planes = _f64(walls.planes, (nd + 1,), "planes").copy()
        if self.planes.shape[0]:
            norm = np.sqrt((self.planes[:, :nd] ** 2).sum(axis=1))
            self.planes /= norm[:, None]
        if period_z_m is not None:
            if nd != 3:
                raise ValueError("period_z_m needs 3D positions (n, 3)")
            if not (isinstance(period_z_m, (int, float, np.floating)) and period_z_m > 0
                    and math.isfinite(period_z_m)):
                raise ValueError(f"period_z_m must be a positive length [m], got {period_z_m!r}")
            if self.planes.shape[0] and np.any(self.planes[:, 2] != 0.0):
                raise ValueError("a plane wall with a normal component along a periodic z "
                                 "cuts the period; planes must have n_z = 0")
        self.period_z_m = float(period_z_m) if period_z_m is not None else 0.0
        if integrator not in C.INTEGRATORS:
            raise ValueError(f"integrator must be one of {sorted(C.INTEGRATORS)}, got {integrator!r}")
        if not 0.0 < overlap_max < 1.0:
            raise ValueError(f"overlap_max must be a fraction of the diameter in (0, 1), "
                             f"got {overlap_max!r}")
        if not 0.0 < skin_over_d <= 2.0:
            raise ValueError(f"skin_over_d must be in (0, 2], got {skin_over_d!r}")
        if escape not in C.ESCAPE_POLICIES:
            raise ValueError(f"escape must be one of {sorted(C.ESCAPE_POLICIES)}, got {escape!r}")
        tang = contact.effective_tangential()
        if tang not in C.TANGENTIAL_MODELS:
            raise ValueError(f"tangential must be one of {sorted(C.TANGENTIAL_MODELS)}, got {tang!r}")
        for name, value in (("density_kg_per_m3", density_kg_per_m3),
                            ("gravity_m_per_s2", gravity_m_per_s2)):
            if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value)):
                raise ValueError(f"{name} must be a finite number, got {value!r}")
        if not density_kg_per_m3 > 0:
            raise ValueError(f"density_kg_per_m3 must be > 0, got {density_kg_per_m3!r}")
        self.contact = contact
        self.kinematics = kinematics or Kinematics.static()
        self.integrator = integrator
        self.gravity = float(gravity_m_per_s2)
        mean_d = 2.0 * float(rad.mean())
        self.mean_diameter_m = mean_d

        # --- what this scene needs, and only that ---
        rolling = contact.rolling_friction > 0.0
        has_spin = tang != "none" or rolling
        width = 1 if nd == 2 else 3          # columns of one spring
        n_hist = 0
        h_t = h_r = -1
        if tang == "cundall_strack":
            h_t, n_hist = n_hist, n_hist + width
        if rolling:
            h_r, n_hist = n_hist, n_hist + width
        self.has_spin = has_spin

        # --- time step ---
        if speed_m_per_s is None:
            speed_m_per_s = max(math.sqrt(self.gravity * mean_d),
                                self.kinematics.peak_speed_m_per_s, 1e-3)
        self.timestep = choose_timestep(
            e_star_pa=contact.e_star_pa, young_modulus_pa=contact.young_modulus_pa,
            poisson_ratio=contact.poisson_ratio, density_kg_per_m3=density_kg_per_m3,
            radius_min_m=float(rad.min()), damping_a_s=contact.damping_a_s,
            speed_m_per_s=speed_m_per_s, fraction=dt_fraction,
            rayleigh_fraction=rayleigh_fraction, overlap_max_over_d=overlap_max,
            shear_damping_n_s_per_m=contact.shear_damping_n_s_per_m if tang == "haff_werner" else None,
            shear_damping_explicit=not contact.hw_implicit, radius_mean_m=float(rad.mean()),
            integrator=integrator,
            g_star_pa=contact.g_star_pa if tang == "cundall_strack" else None,
            tangential_damping_implicit=contact.cs_implicit)
        self.dt = float(dt_s) if dt_s is not None else self.timestep.dt_s
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"dt_s must be a positive number, got {dt_s!r}")

        # --- particle arrays ---
        self.pos = pos
        self.rad = rad
        self.mass = density_kg_per_m3 * 4.0 / 3.0 * np.pi * rad ** 3
        self.inv_m = 1.0 / self.mass
        self.inertia = 0.4 * self.mass * rad ** 2
        self.vel = (np.zeros((n, nd)) if velocities_m_per_s is None
                    else _f64(velocities_m_per_s, (nd,), "velocities_m_per_s").copy())
        if self.vel.shape[0] != n:
            raise ValueError("velocities_m_per_s needs one row per particle")
        spin_shape = (n if has_spin else 0,) + (() if nd == 2 else (3,))
        self.spin = np.zeros(spin_shape)
        if spins_rad_per_s is not None:
            spins = np.asarray(spins_rad_per_s, dtype=np.float64)
            if not has_spin:
                raise ValueError("spins_rad_per_s given, but this contact model has no spins "
                                 "(no friction and no rolling resistance)")
            if spins.shape != spin_shape or not np.all(np.isfinite(spins)):
                raise ValueError(f"spins_rad_per_s must be finite with shape {spin_shape}, "
                                 f"got {spins.shape}")
            self.spin[:] = spins
        self.angle = np.zeros(spin_shape)
        self.torque = np.zeros(spin_shape)
        self.force = np.zeros((n, nd))
        self.active = np.ones(n, dtype=np.uint8)
        self.image = np.zeros(n, dtype=np.int64)
        self.pos0 = pos.copy()

        # --- parameters ---
        self.prm = np.zeros(C.N_PRM)
        self.prm[C.P_E_STAR] = contact.e_star_pa
        self.prm[C.P_A] = contact.damping_a_s
        self.prm[C.P_MU] = contact.friction
        self.prm[C.P_GAMMA_S] = contact.shear_damping_n_s_per_m or 0.0
        self.prm[C.P_G_STAR] = contact.g_star_pa
        self.prm[C.P_MU_ROLL] = contact.rolling_friction
        self.prm[C.P_DT] = self.dt
        self.prm[C.P_SKIN] = skin_over_d * mean_d
        self.prm[C.P_OVERLAP_MAX] = overlap_max
        self.prm[C.P_GRAVITY] = self.gravity
        self.prm[C.P_ROLL_DAMP] = C.ROLL_DAMPING_RATIO
        self.flg = np.zeros(C.N_FLG, dtype=np.int64)
        self.flg[C.F_TANGENTIAL] = C.TANGENTIAL_MODELS[tang]
        self.flg[C.F_ROLLING] = int(rolling)
        self.flg[C.F_INTEGRATOR] = C.INTEGRATORS[integrator]
        self.flg[C.F_ROTATING] = int(self.kinematics.rotating)
        self.flg[C.F_ESCAPE] = C.ESCAPE_POLICIES[escape]
        self.flg[C.F_HW_IMPLICIT] = int(contact.hw_implicit)
        self.flg[C.F_CS_IMPLICIT] = int(contact.cs_implicit)
        self.flg[C.F_H_T] = h_t
        self.flg[C.F_H_R] = h_r

        # --- box, grid and lists ---
        skin = self.prm[C.P_SKIN]
        r_all = np.concatenate([rad, self.wall_rad])
        self.cell_size = 2.0 * float(r_all.max()) + skin
        self.domain = self._domain(domain_m, mean_d)
        lo, hi = self.domain[:nd], self.domain[nd:]
        cutoff = self.cell_size
        if nd == 3:
            # a mostly empty 3D domain would make a huge grid (every cell is cleared at
            # each rebuild): cells grow until there are at most a few per particle
            limit = C.MAX_CELLS_PER_PARTICLE * (n + self.wall_pos.shape[0]) + C.MIN_CELLS
            self.cell_size = max(self.cell_size, float(np.prod(hi - lo) / limit) ** (1 / 3))
        period = (0.0,) * (nd - 1) + (self.period_z_m,)
        self.box = Box(tuple(map(float, lo)), tuple(map(float, hi)), period,
                       float(self.cell_size))
        if self.period_z_m:
            if not self.period_z_m > 2.0 * cutoff:
                raise ValueError(
                    f"period_z_m = {self.period_z_m:.4g} m must exceed twice the neighbour "
                    f"cut-off 2 (2 R_max + skin) = {2 * cutoff:.4g} m, so that a "
                    "particle meets at most one image of another")
            self.wall_pos[:, 2] = lo[2] + np.mod(self.wall_pos[:, 2] - lo[2], self.period_z_m)
            self.wall_pos[self.wall_pos[:, 2] >= hi[2], 2] -= self.period_z_m
        self._wcell = bin_walls(self.wall_pos, self.box)
        # Partners within the skin of one particle are bounded by packing spheres of the
        # smallest radius (less the overlap guard) in a ball (2D: disk) of radius
        # 2 R_max + skin + r_min; in 3D the half list holds at most half of them in total.
        r_min = float(r_all.min()) * (1.0 - overlap_max)
        per = int(((2.0 * float(r_all.max()) + skin + r_min) / r_min) ** nd) + 1
        n_w = self.wall_pos.shape[0]
        if nd == 2:
            cap = n * per + 16
            cap_w = (n * per + 16) if n_w else 1
        else:
            cap = n * per // 2 + 16
            cap_w = (min(n, n_w) * per + 16) if n_w else 1
        n_pl = self.planes.shape[0]
        n_t, cap_t = (n + 1, cap) if nd == 3 else (0, 0)   # touching pairs: 3D only
        self.lists = Lists(
            np.zeros(n + 1, np.int64), np.zeros(cap, np.int32), np.zeros((cap, n_hist)),
            np.zeros(n + 1, np.int64), np.zeros(cap_w, np.int32), np.zeros((cap_w, n_hist)),
            np.zeros(cap), np.zeros(cap_w), np.zeros(n + 1, np.int64),
            np.zeros(max(n * n_pl, 1), np.int32), np.zeros((n * n_pl, n_hist)),
            np.zeros(n_t, np.int64), np.zeros(cap_t, np.int64),
            np.zeros((cap_t, 4)))
        self._scratch = Scratch(
            np.zeros(n + 1, np.int64), np.zeros(cap, np.int32), np.zeros((cap, n_hist)),
            np.zeros(n + 1, np.int64), np.zeros(cap_w, np.int32), np.zeros((cap_w, n_hist)),
            np.zeros(grid_cells(self.box) + 1, np.int64), np.zeros(n, np.int64))
        if self.integrator == "gear":
            self.gpos, self.gang = empty_gear_state(n, nd, has_spin)
        self.t = 0.0
        self.removed = 0
        self.rebuilds = 0
        self._r_min = float(rad.min())
        self._density = float(density_kg_per_m3)
        st, _ = self._rebuild_now()
        if st in (C.ST_PLANE, C.ST_ESCAPE):
            where = "a plane wall's far side" if st == C.ST_PLANE else "the closed domain"
            raise ValueError(f"a particle starts outside the container (beyond {where}); "
                             "check the initial positions against the walls and domain_m")
        self._check(st, self.t, 0.0)
        self._prime_forces()

    def _domain(self, domain_m, mean_d):
        """The grid's domain as an array (lo..., hi...) [m], checked."""
        nd = self.dimension
        names = ("xmin, ymin, xmax, ymax" if nd == 2
                 else "xmin, ymin, zmin, xmax, ymax, zmax")
        if domain_m is None:
            pts = np.vstack([self.pos, self.wall_pos]) if self.wall_pos.size else self.pos
            lo = pts.min(axis=0) - 10 * mean_d
            hi = pts.max(axis=0) + 10 * mean_d
            if self.period_z_m:
                lo[2], hi[2] = 0.0, self.period_z_m
            domain = np.concatenate([lo, hi])
        else:
            domain = np.array(domain_m, dtype=np.float64).ravel()
            if domain.shape != (2 * nd,):
                raise ValueError(f"domain_m must be ({names}), got {domain_m!r}")
            if self.period_z_m and not math.isclose(domain[5] - domain[2], self.period_z_m,
                                                    rel_tol=1e-12):
                raise ValueError(f"with period_z_m = {self.period_z_m!r} m the domain's z "
                                 f"range must be one period, got {domain_m!r}")
            if self.period_z_m:
                domain[5] = domain[2] + self.period_z_m
        if not (np.all(np.isfinite(domain)) and np.all(domain[nd:] > domain[:nd])):
            raise ValueError(f"domain_m must be ({names}), got {domain_m!r}")
        return domain

    # ----------------------------------------------------------------------------------
    def set_kinematics(self, kinematics):
        """Move the container by ``kinematics`` (a :class:`Kinematics`) from now on: a
        coupled run hands the engine each chunk's table as it is computed (the ship's roll
        with the cargo's moment fed back). The time step stays as chosen; the table's
        times are absolute, like the run's."""
        if not isinstance(kinematics, Kinematics):
            raise ValueError(f"kinematics must be a Kinematics table, got {type(kinematics)!r}")
        self.kinematics = kinematics
        self.flg[C.F_ROTATING] = int(kinematics.rotating or self.flg[C.F_ROTATING])

    def bundles(self):
        """The kernels' arguments (P, L, S, W, M, B) of :mod:`.bundles`, sharing this
        simulation's arrays (in 2D the spin-like arrays as (n, 1) views). Built on each
        call, so a pickled and restored simulation stays consistent."""
        nd = self.dimension

        def col(a):
            return a.reshape(a.shape[0], 1) if nd == 2 else a
        P = Particles(self.pos, self.vel, col(self.spin), col(self.angle), self.force,
                      col(self.torque), self.rad, self.mass, self.inv_m, self.inertia,
                      self.active, self.pos0, self.image)
        W = WallSet(self.wall_pos, self.wall_rad, self.planes, *self._wcell)
        M = Model(self.prm, self.flg, self.kinematics.table)
        return P, self.lists, self._scratch, W, M, self.box

    def gear_state(self):
        """The Gear derivatives as :data:`.bundles.GearState` (views of gpos, gang)."""
        gang = self.gang.reshape(4, -1, 1) if self.dimension == 2 else self.gang
        return GearState(self.gpos, gang)

    @property
    def pl_hist(self):
        """Plane-wall contact history (n * P, nh), row i * P + q (part of :attr:`lists`)."""
        return self.lists.pl_hist

    def _rebuild_now(self):
        st, rem = _rebuild(*self.bundles())
        self.removed += rem
        self.rebuilds += 1
        return st, rem

    def _prime_forces(self):
        # the forces at t = 0 without advancing the contact springs (history is a state
        # of the steps taken, and none has been taken yet): evaluate on copies
        P, L, _, W, M, B = self.bundles()
        L = L._replace(pp_hist=L.pp_hist.copy(), pw_hist=L.pw_hist.copy(),
                       pl_hist=L.pl_hist.copy())
        st, ov, _ = _compute_forces(self.t, P, L, W, M, B)
        if st == C.ST_OK and ov > self.prm[C.P_OVERLAP_MAX]:
            st = C.ST_OVERLAP          # the initial placement already overlaps too much
        self._check(st, self.t, ov)
        if self.integrator == "gear":
            self.gpos[:] = 0.0
            self.gpos[0] = 0.5 * self.dt ** 2 * self.force * self.inv_m[:, None]
            self.gang[:] = 0.0
            if self.has_spin:
                inertia = self.inertia if self.dimension == 2 else self.inertia[:, None]
                self.gang[0] = 0.5 * self.dt ** 2 * self.torque / inertia

    def _check(self, status, t, max_ov):
        if status == C.ST_OK:
            return
        where = f"at t = {t:.6g} s (dt = {self.dt:.3g} s)"
        fix_dt = ("lower the dt fraction (or dt_s) so the step resolves the contacts; "
                  f"the automatic step here would be {self.timestep.dt_s:.3g} s "
                  f"(bound: {self.timestep.binding})")
        msgs = {
            C.ST_OVERLAP: (f"largest overlap reached {100 * max_ov:.3g} % of the particle "
                           f"diameter (guard {100 * self.prm[C.P_OVERLAP_MAX]:.3g} %) {where}: "
                           "the contacts are too soft for the load or hit too fast; soften "
                           "less (stiffness scale closer to 1) or " + fix_dt),
            C.ST_NONFINITE: f"a particle position became non-finite {where}: the "
                            "integration blew up; " + fix_dt,
            C.ST_PLANE: f"a particle centre crossed a plane wall {where}; " + fix_dt,
            C.ST_ESCAPE: f"a particle left the closed container {where}; " + fix_dt,
            C.ST_OVERFLOW: (f"neighbour list overflow {where}: more partners within the "
                            "skin than non-overlapping spheres allow; " + fix_dt),
        }
        raise EngineError(msgs.get(status, f"engine status {status} {where}"),
                          kind=C.FAILURE_KINDS.get(status, "numerical"))

    # ----------------------------------------------------------------------------------
    def advance(self, n_steps):
        """Advance ``n_steps`` steps as one chunk; return the observables vector
        (see :data:`config.OBSERVABLE_NAMES`) at its end. Raises :class:`EngineError`
        on a guard, with the state left at the failing step."""
        n_steps = int(n_steps)
        if self.integrator == "gear":
            res = _advance_gear(n_steps, self.t, *self.bundles(), self.gear_state())
        else:
            res = _advance_verlet(n_steps, self.t, *self.bundles())
        st, done, t, max_ov, rebuilds, removed, contacts = res
        self.t = t
        self.rebuilds += rebuilds
        self.removed += removed
        self._check(st, t, max_ov)
        self._check_chunk_end(max_ov > 0.0)
        return self.observe(max_ov, contacts, rebuilds)

    def _check_chunk_end(self, touched):
        """Guards that need the whole state: every value finite (a NaN force on a chunk's
        last step shows only in the closing kick), and, when anything touched during the
        chunk, the step still resolving a contact at the fastest particle's speed (an
        unresolved impact can gain energy while its overlap stays under the guard)."""
        a = self.active_mask
        if not (np.all(np.isfinite(self.pos[a])) and np.all(np.isfinite(self.vel[a]))
                and (not self.has_spin or np.all(np.isfinite(self.spin[a])))):
            self._check(C.ST_NONFINITE, self.t, 0.0)
        if not (touched and a.any()):
            return
        v_max = float(np.sqrt((self.vel[a] ** 2).sum(axis=1).max()))
        if v_max <= 0:
            return
        t_c = shortest_contact_time_s(self.contact.e_star_pa, self._density, self._r_min,
                                      v_max)
        if self.dt > C.DT_RESOLUTION_MAX * t_c:
            safe = C.DEFAULT_DT_FRACTION * t_c
            raise EngineError(
                f"at t = {self.t:.6g} s a particle moves at {v_max:.3g} m/s; a contact at that "
                f"speed lasts {t_c:.3g} s, which the step dt = {self.dt:.3g} s does not "
                f"resolve (more than {C.DT_RESOLUTION_MAX:g} of it): lower dt to about "
                f"{safe:.3g} s (dt fraction {C.DEFAULT_DT_FRACTION:g} at that speed)",
                kind="dt")

    def run(self, chunk_steps, observer=None, t_end_s=None):
        """The time loop every protocol drives the engine with: advance ``chunk_steps``
        steps at a time; after each chunk ``observer(sim, obs)`` is called with the chunk's
        observables (see :data:`config.OBSERVABLE_NAMES`) and the run stops when it returns
        a true value, or once the simulated time reaches ``t_end_s`` [s] (None: no limit;
        then the observer must stop the run). An observer reads the state and records what
        it needs; it never changes the state. Returns the number of chunks advanced."""
        chunk_steps = int(chunk_steps)
        if chunk_steps < 1:
            raise ValueError(f"chunk_steps must be at least 1, got {chunk_steps!r}")
        if observer is None and t_end_s is None:
            raise ValueError("run needs an end: t_end_s or an observer that stops it")
        chunks = 0
        while t_end_s is None or self.t < t_end_s:
            obs = self.advance(chunk_steps)
            chunks += 1
            if observer is not None and observer(self, obs):
                break
        return chunks

    # ----------------------------------------------------------------------------------
    def observe(self, max_ov=0.0, contacts=None, rebuilds=0):
        """Observables of the current state (container frame, SI); along a periodic z the
        mass centre is that of the unwrapped positions."""
        a = self.active.astype(bool)
        m = self.mass[a]
        mt = m.sum()
        out = np.zeros(C.N_OBS)
        out[C.O_TIME] = self.t
        if mt > 0:
            com = (m[:, None] * self.unwrapped_positions()[a]).sum(0) / mt
            vcom = (m[:, None] * self.vel[a]).sum(0) / mt
            out[C.O_COM_X:C.O_COM_Y + 1] = com[:2]
            out[C.O_VCOM_X:C.O_VCOM_Y + 1] = vcom[:2]
            if self.dimension == 3:
                out[C.O_COM_Z] = com[2]
                out[C.O_VCOM_Z] = vcom[2]
        out[C.O_KE_TRANS] = 0.5 * float((m * (self.vel[a] ** 2).sum(1)).sum())
        if self.has_spin:
            w2 = self.spin[a] ** 2
            if self.dimension == 3:
                w2 = w2.sum(1)
            out[C.O_KE_ROT] = 0.5 * float((self.inertia[a] * w2).sum())
        out[C.O_MAX_OVERLAP] = max_ov
        overlaps = self.contact_overlaps()
        out[C.O_CONTACTS] = overlaps.shape[0] if contacts is None else contacts
        out[C.O_ACTIVE] = a.sum()
        k = 4.0 / 3.0 * self.contact.e_star_pa
        out[C.O_ELASTIC] = float((0.4 * k * np.sqrt(overlaps[:, 1]) * overlaps[:, 0] ** 2.5).sum())
        out[C.O_REBUILDS] = rebuilds
        return out

    def unwrapped_positions(self):
        """Positions (n, nd) [m] with the periodic wraps along z undone (a copy)."""
        pos = self.pos.copy()
        if self.period_z_m:
            pos[:, 2] += self.image * self.period_z_m
        return pos

    def _separation(self, a, b):
        """|b - a| [m] row by row, with the minimum image along a periodic z."""
        d = b - a
        if self.dimension == 2:
            return np.hypot(d[:, 0], d[:, 1])
        if self.period_z_m:
            d[:, 2] -= self.period_z_m * np.round(d[:, 2] / self.period_z_m)
        return np.sqrt((d ** 2).sum(axis=1))

    def contact_overlaps(self):
        """(c, 2) array of (overlap [m], R_eff [m]) of every touching contact."""
        rows = []
        L = self.lists
        i = np.repeat(np.arange(self.n), np.diff(L.pp_start))
        j = L.pp_j[:L.pp_start[-1]]
        rs = self.rad[i] + self.rad[j]
        ov = rs - self._separation(self.pos[i], self.pos[j])
        rows.append(np.column_stack([ov, self.rad[i] * self.rad[j] / rs]))
        if self.wall_pos.shape[0]:
            i = np.repeat(np.arange(self.n), np.diff(L.pw_start))
            j = L.pw_j[:L.pw_start[-1]]
            rs = self.rad[i] + self.wall_rad[j]
            ov = rs - self._separation(self.pos[i], self.wall_pos[j])
            rows.append(np.column_stack([ov, self.rad[i] * self.wall_rad[j] / rs]))
        if self.planes.shape[0]:
            nd = self.dimension
            a = np.flatnonzero(self.active)
            dist = self.pos[a] @ self.planes[:, :nd].T - self.planes[:, nd]
            ov = self.rad[a, None] - dist
            r = np.broadcast_to(self.rad[a, None], ov.shape)
            rows.append(np.column_stack([ov.ravel(), r.ravel()]))
        allrows = np.vstack(rows)
        return allrows[allrows[:, 0] > 0]

    @property
    def n(self):
        return self.pos.shape[0]

    @property
    def active_mask(self):
        return self.active.astype(bool)
