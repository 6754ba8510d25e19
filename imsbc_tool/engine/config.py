"""Engine constants in one place: array slots, status codes, numerical defaults.

Every number a kernel uses that is not a material property lives here, with its unit.
Module-level integers are read by numba as compile-time constants.
"""

from ..constants import STANDARD_GRAVITY  # noqa: F401  (g is defined once, there)

# --- slots of the float parameter vector handed to the kernels (``prm``) -------------
P_E_STAR = 0          # effective Young modulus E* [Pa]
P_A = 1               # viscoelastic damping constant A [s]
P_MU = 2              # sliding friction coefficient [-]
P_GAMMA_S = 3         # Haff-Werner shear damping gamma_s [N s/m]
P_G_STAR = 4          # effective shear modulus G* (Mindlin) [Pa]
P_MU_ROLL = 5         # rolling friction coefficient mu_r [-]
P_DT = 6              # time step [s]
P_SKIN = 7            # Verlet-list skin [m]
P_OVERLAP_MAX = 8     # guard: largest allowed overlap / pair diameter [-]
P_GRAVITY = 9         # lab-frame gravitational acceleration g (pointing to -y) [m/s^2]
P_ROLL_DAMP = 10      # EPSD rolling damping ratio eta_r [-]
N_PRM = 11

# --- integer flags (``flg``) --------------------------------------------------------
F_TANGENTIAL = 0      # one of TANG_*
F_ROLLING = 1         # 1 when rolling resistance is modelled
F_INTEGRATOR = 2      # one of INT_*
F_ROTATING = 3        # 1 when the container motion rotates (rotation terms needed)
F_ESCAPE = 4          # one of ESCAPE_*
F_HW_IMPLICIT = 5     # 1: semi-implicit Haff-Werner viscous branch
F_H_T = 6             # first history column of the tangential spring, -1 if none
F_H_R = 7             # first history column of the rolling spring, -1 if none
                      # (a spring is 1 column in 2D, a 3-vector of 3 columns in 3D)
F_CS_IMPLICIT = 8     # 1: semi-implicit Cundall-Strack tangential damping
N_FLG = 9

TANG_NONE = 0         # frictionless
TANG_HAFF_WERNER = 1
TANG_CUNDALL_STRACK = 2
TANGENTIAL_MODELS = {"none": TANG_NONE, "haff_werner": TANG_HAFF_WERNER,
                     "cundall_strack": TANG_CUNDALL_STRACK}

INT_VERLET = 0
INT_GEAR = 1
INTEGRATORS = {"verlet": INT_VERLET, "gear": INT_GEAR}

ESCAPE_REMOVE = 0     # particles leaving the domain are removed and counted
ESCAPE_ERROR = 1      # leaving the domain is an error (closed containers)
ESCAPE_POLICIES = {"remove": ESCAPE_REMOVE, "error": ESCAPE_ERROR}

# --- status codes returned by the chunk driver ----------------------------------------
ST_OK = 0
ST_OVERLAP = 1        # largest overlap exceeded P_OVERLAP_MAX
ST_NONFINITE = 2      # a position or velocity is not finite
ST_PLANE = 3          # a particle centre crossed a plane wall
ST_ESCAPE = 4         # a particle left the domain of a closed container
ST_OVERFLOW = 5       # a neighbour list ran out of room
# what kind of failure each status is (EngineError.kind): "overlap" (contacts too soft for
# the load or the impact), "dt" (the step does not resolve the motion: non-finite values,
# a wall crossed, a list overflow, an unresolved impact), "escape" (a closed container lost
# a particle), "settle" (a bed that does not come to rest)
FAILURE_KINDS = {ST_OVERLAP: "overlap", ST_NONFINITE: "dt", ST_PLANE: "dt", ST_ESCAPE: "escape",
                 ST_OVERFLOW: "dt"}

# --- slots of the observables vector returned per chunk ------------------------------
O_TIME = 0            # simulated time at the end of the chunk [s]
O_COM_X = 1           # mass centre, container frame [m]
O_COM_Y = 2
O_VCOM_X = 3          # mass-centre velocity, container frame [m/s]
O_VCOM_Y = 4
O_KE_TRANS = 5        # translational kinetic energy, container frame [J]
O_KE_ROT = 6          # rotational kinetic energy [J]
O_MAX_OVERLAP = 7     # largest overlap / pair diameter during the chunk [-]
O_CONTACTS = 8        # number of touching pairs (incl. walls) at the end [-]
O_ACTIVE = 9          # particles still in the domain [-]
O_ELASTIC = 10        # elastic energy stored in contacts, (8/15)... see observe [J]
O_REBUILDS = 11       # neighbour-list rebuilds during the chunk [-]
O_COM_Z = 12          # 3D: mass centre along the depth z, from unwrapped positions [m]
O_VCOM_Z = 13         # 3D: mass-centre velocity along z [m/s] (both 0 in 2D)
N_OBS = 14
OBSERVABLE_NAMES = ("time_s", "com_x_m", "com_y_m", "vcom_x_m_per_s", "vcom_y_m_per_s",
                    "ke_trans_j", "ke_rot_j", "max_overlap_over_d", "contacts",
                    "active", "elastic_energy_j", "rebuilds", "com_z_m", "vcom_z_m_per_s")

# --- numerical defaults ---------------------------------------------------------------
# Gear fifth-order predictor-corrector coefficients for second-order equations with
# velocity-dependent forces (Allen & Tildesley 1987, table E.2; Poeschel & Schwager 2005).
GEAR_C = (3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0)

DEFAULT_SKIN_OVER_D = 0.25        # Verlet skin / mean diameter [-]
DEFAULT_OVERLAP_MAX = 0.02        # guard on overlap / diameter (DESIGN.md) [-]
DEFAULT_DT_FRACTION = 0.02        # dt = fraction * Hertz contact time (t_c / 50)
DT_RESOLUTION_MAX = 0.2          # guard: dt <= 0.2 t_c at the fastest particle's speed
RAYLEIGH_FRACTION = 0.2           # dt <= 0.2 * Rayleigh time (common DEM practice)
VISCOUS_SAFETY = 0.5              # dt <= 0.5 * (2 m / gamma) for every explicit viscous term
# Gear's predictor-corrector tolerates far less damping per step than Verlet: a head-on
# collision gains energy once dt gamma_n / m_eff exceeds about 0.3 at the overlap scale
# (benchmarks/viscous_step.py), so its stability bounds take dt <= 0.1 * (2 m / gamma).
VISCOUS_SAFETY_BY_INTEGRATOR = {"verlet": VISCOUS_SAFETY, "gear": 0.1}
# The Cundall-Strack tangential damping taken semi-implicitly (ContactModel.cs_implicit)
# adds no stability limit of its own (the spring's remains, which the Hertz bound keeps),
# but it resolves the contact's tangential transient less well as x = gamma_t dt / m_t
# grows. Its bound is this factor times the explicit one: there (x =
# 1.4 at the guard overlap) a sphere's damped tangential oscillation on a plane is closer
# to the analytic solution (RMS force error 0.25 to 0.41 of the RMS force for restitution
# 0.2 to 0.05) than the explicit form is at its own bound (0.45 to 0.50; tests/
# test_damping.py).
CS_IMPLICIT_STEP_GAIN = 1.4
# The largest dt / T at which a head-on collision of dimensionless damping
# y = A rho^(2/5) v^(1/5) keeps its restitution within 0.8 % of the ODE solve, with every
# smaller step too (rho = k / m_eff, T = rho^(-2/5) v^(-1/5): the Hertz contact time is
# 3.2181 T). Measured with the engine by benchmarks/viscous_step.py (restitutions 0.05 to
# 0.8; the ratios tried end at 0.4, so 0.362 and 0.4 mean "no bound below the grid's end").
# Verlet's damping lags by half a step (a first-order error): y dt / T ~ 0.06 for strong
# damping; Gear is accurate to y dt / T ~ 0.2 and then gains energy abruptly.
VISCOUS_STEP_TABLE = (   # (y, dt/T verlet, dt/T gear), y decreasing
    (6.281, 0.009942, 0.04023),
    (4.943, 0.01214, 0.04913),
    (3.783, 0.01482, 0.05999),
    (2.725, 0.0221, 0.08094),
    (2.11, 0.02982, 0.09884),
    (1.396, 0.04913, 0.1474),
    (0.9795, 0.07325, 0.2197),
    (0.698, 0.1334, 0.2965),
    (0.4914, 0.1799, 0.362),
    (0.3309, 0.362, 0.4),
    (0.2011, 0.362, 0.4),
)
ROLL_DAMPING_RATIO = 0.3          # EPSD rolling damping ratio (Ai et al. 2011)
# 1/m_t = (1/m + R^2/J) summed over both bodies; for a solid sphere (J = 2/5 m R^2)
# 1 + m R^2 / J = 3.5, so m_t = m_eff / 3.5 (the engine models solid spheres only).
SPHERE_TANGENTIAL_MASS_FACTOR = 3.5
DIAMETER_CLIP_SIGMA = 3.0         # diameters drawn normal, clipped at +-3 sigma
# 3D cell grid: at most MAX_CELLS_PER_PARTICLE cells per particle (plus MIN_CELLS); a
# sparse domain gets larger cells instead of a grid mostly empty (a dense bed has about
# one cell per 3 particles at the smallest cell edge, 2 R_max + skin)
MAX_CELLS_PER_PARTICLE = 8
MIN_CELLS = 4096

# 3D springs are re-projected into the current tangent plane once their component along
# the contact normal exceeds this fraction of their length (LAMMPS uses the same 1e-10)
SPRING_FRAME_TOL = 1e-10

# --- numba options shared by every kernel ---------------------------------------------
# error_model="numpy": no ZeroDivisionError branches in the hot loops (the guards check
# finiteness explicitly). fastmath without 'nnan'/'ninf', so the NaN guards stay valid.
JIT_OPTIONS = dict(cache=True, error_model="numpy",
                   fastmath={"nsz", "arcp", "contract", "afn", "reassoc"})
