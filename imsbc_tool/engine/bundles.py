"""The kernels' arguments, bundled: a few namedtuples of arrays instead of two dozen loose
positional arguments. Namedtuples of arrays pass into cached numba functions at no cost
(``jitclass`` would not cache); the arrays inside are shared with :class:`.Simulation`,
so a kernel that writes ``P.pos`` writes the simulation's positions.

The dimension is a compile-time constant of every kernel: ``nd = len(B.lo)`` is the
length of a tuple, which is part of the tuple's numba type, so numba compiles one
specialisation for 2D and one for 3D from the same source, and in the 2D one every
``if nd == 3:`` branch is folded away (the 2D code does no 3D work).

Shapes (n particles, nd = 2 or 3 dimensions, ns = 1 spin component in 2D and 3 in 3D,
W wall particles, P plane walls, nh history columns, K kinematics samples):

* :data:`Particles`: pos, vel, force, pos0 (n, nd) [m, m/s, N, m]; spin, angle, torque
  (n, ns) [rad/s, rad, N m] or (0, ns) when no law needs spin; rad, mass, inv_m, inertia
  (n) [m, kg, 1/kg, kg m^2]; active (n) uint8; image (n) int64, the number of periods a
  particle was wrapped by along a periodic z (its unwrapped z is z + image * period).
  ``pos0`` holds the positions at the last neighbour-list build. In 3D ``angle`` is the
  integrated rotation vector (the integral of the spin, not an orientation: a sphere's
  orientation does not enter its physics).
* :data:`Lists`: the neighbour lists and contact history (layout in :mod:`.neighbors`):
  pp_start (n+1), pp_j (cap), pp_hist (cap, nh), pw_start (n+1), pw_j (cap_w),
  pw_hist (cap_w, nh), pp_sre (cap), pw_sre (cap_w) = sqrt(R_eff) [m^0.5], pl_start
  (n+1), pl_q (n P), pl_hist (n P, nh); in 3D (length 0 in 2D) the force evaluation's
  buffer of the touching pairs, laid out as the half list: pp_touch_start (n+1),
  pp_touch (cap) int64 their list slots, pp_touch_d (cap, 4) r_j - r_i [m] and its
  square [m^2] (written by each evaluation, no state between them).
* :data:`Scratch`: the arrays a rebuild writes before swapping them in (the first six
  fields of a Lists) and the particles' cell grid (cell_start (cells+1), cell_items (n)).
* :data:`WallSet`: pos (W, nd), rad (W) [m]; planes (P, nd+1) rows (normal, c) with the
  particles on the side normal . r > c [m] (normals of unit length); the wall particles'
  cell grid cell_start, cell_items, built once (walls never move in the container frame).
* :data:`Model`: prm (N_PRM) floats and flg (N_FLG) integers (slots in :mod:`.config`),
  kin (K, 6) the container's kinematics table (:mod:`.kinematics`).
* :data:`Box`: lo, hi (nd-tuples) [m], the domain of the cell grid (a particle outside it
  is removed or stops the run); period (nd-tuple) [m], 0 along an axis that is not
  periodic (only z can be periodic, and then lo[2], hi[2] = lo[2] + period span one
  period); cell [m], the smallest cell edge (2 R_max + skin).
* :data:`GearState`: gpos (4, n, nd) and gang (4, n, ns), the scaled derivatives r2..r5 of
  position and rotation (:mod:`.integrators`).
"""
from collections import namedtuple

Particles = namedtuple("Particles", "pos vel spin angle force torque rad mass inv_m inertia "
                                    "active pos0 image")
Lists = namedtuple("Lists", "pp_start pp_j pp_hist pw_start pw_j pw_hist pp_sre pw_sre "
                            "pl_start pl_q pl_hist pp_touch_start pp_touch pp_touch_d")
Scratch = namedtuple("Scratch", "pp_start pp_j pp_hist pw_start pw_j pw_hist cell_start "
                                "cell_items")
WallSet = namedtuple("WallSet", "pos rad planes cell_start cell_items")
Model = namedtuple("Model", "prm flg kin")
Box = namedtuple("Box", "lo hi period cell")
GearState = namedtuple("GearState", "gpos gang")
