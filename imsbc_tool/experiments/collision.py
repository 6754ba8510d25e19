"""Head-on collision of two mean particles: the engine's restitution, contact time and
largest overlap beside the independent ODE solve of :mod:`imsbc_tool.contact_theory`."""
import copy
from dataclasses import dataclass

from .. import contact_theory
from ..engine import Simulation
from ..engine.config import DEFAULT_DT_FRACTION, O_MAX_OVERLAP, RAYLEIGH_FRACTION
from ..scenes import material_contact

CHUNK_STEPS = 200   # steps advanced at once inside a contact (see head_on_collision)


@dataclass(frozen=True)
class CollisionResult:
    speed_m_per_s: float
    restitution: float
    restitution_reference: float
    contact_time_s: float
    contact_time_reference_s: float
    max_overlap_m: float
    max_overlap_reference_m: float
    dt_s: float
    integrator: str
    steps: int

    def todict(self):
        return dict(self.__dict__)


def _crossing(t0, t1, g0, g1):
    """Time where a quantity linear between (t0, g0) and (t1, g1) crosses zero [s]."""
    return t0 + (t1 - t0) * g0 / (g0 - g1)


def head_on_collision(material, speed_m_per_s, stiffness_scale=1.0,
                      dt_fraction=DEFAULT_DT_FRACTION, integrator="verlet", dt_s=None,
                      rayleigh_fraction=RAYLEIGH_FRACTION):
    """Collide two mean particles of ``material`` at relative speed ``speed_m_per_s`` [m/s]
    without gravity, at the engine's automatic step for that speed (or ``dt_s`` [s]).
    Contact starts when the overlap xi turns positive and ends when the normal force
    k sqrt(xi) (xi + A xi') returns to zero; both instants are interpolated linearly
    between steps."""
    if not speed_m_per_s > 0:
        raise ValueError(f"speed must be > 0 m/s, got {speed_m_per_s!r}")
    cc, model = material_contact(material, stiffness_scale)
    r = cc.mean_radius_m

    def make(gap):
        return Simulation([[-r - gap, 0.0], [r + gap, 0.0]], [r, r], cc.density_kg_per_m3,
                          model, velocities_m_per_s=[[0.5 * speed_m_per_s, 0.0],
                                                     [-0.5 * speed_m_per_s, 0.0]],
                          gravity_m_per_s2=0.0, speed_m_per_s=speed_m_per_s,
                          dt_fraction=dt_fraction, integrator=integrator, overlap_max=0.2,
                          dt_s=dt_s, rayleigh_fraction=rayleigh_fraction)

    # start 1.5 steps of travel apart, so the contact begins within the second step
    sim = make(0.75 * speed_m_per_s * make(0.0).dt)
    a = cc.damping_a_s

    def gauges(sim):
        xi = 2 * r - (sim.pos[1, 0] - sim.pos[0, 0])
        xi_dot = sim.vel[0, 0] - sim.vel[1, 0]
        return xi, xi + a * xi_dot

    limit = int(20 * contact_theory.hertz_contact_time_s(
        cc.k_mean_n_per_m1p5, cc.m_eff_mean_kg, speed_m_per_s) / sim.dt) + 1000
    # (time, overlap, force gauge) of the last step, the contact's start and end times,
    # the largest overlap and the steps taken
    watch = {"prev": (sim.t, *gauges(sim)), "t_start": None, "t_end": None, "xi_max": 0.0,
             "steps": 0}

    def step(sim):
        """One step; find the contact's start and end (interpolated within the step)."""
        sim.advance(1)
        watch["steps"] += 1
        t, (xi, f) = sim.t, gauges(sim)
        t_prev, xi_prev, f_prev = watch["prev"]
        if watch["t_start"] is None and xi > 0 >= xi_prev:
            watch["t_start"] = _crossing(t_prev, t, xi_prev, xi)
        if watch["t_start"] is not None:
            watch["xi_max"] = max(watch["xi_max"], xi)
            if f <= 0 < f_prev and t > watch["t_start"]:
                watch["t_end"] = _crossing(t_prev, t, f_prev, f)
        watch["prev"] = (t, xi, f)

    while watch["t_start"] is None and watch["steps"] < limit:
        step(sim)
    # Inside the contact, CHUNK_STEPS steps at a time (a step's Python overhead is 100x
    # the two particles' arithmetic); the chunk in which the contact ends is rewound and
    # stepped one step at a time, so every number is that of the step-by-step run to
    # round-off (Verlet joins the half kicks of a chunk's steps; Gear's chunk overlap is
    # that of its predicted positions, within 1e-7 of the corrected ones at the peak).
    while watch["t_end"] is None and watch["steps"] < limit:
        n = min(CHUNK_STEPS, limit - watch["steps"])
        before, watched = copy.deepcopy(sim), dict(watch)
        obs = sim.advance(n)
        xi, f = gauges(sim)
        if xi > 0 and f > 0:          # still pressed together: the contact goes on
            watch.update(prev=(sim.t, xi, f), steps=watch["steps"] + n,
                         xi_max=max(watch["xi_max"], obs[O_MAX_OVERLAP] * 2 * r))
            continue
        sim = before
        watch.clear()
        watch.update(watched)
        for _ in range(n):
            step(sim)
            if watch["t_end"] is not None:
                break
    t_start, t_end, xi_max, steps = (watch[k] for k in ("t_start", "t_end", "xi_max",
                                                         "steps"))
    if t_end is None:
        raise RuntimeError("the collision did not end within 20 contact times")
    sim.advance(5)   # the pair separates; the relative velocity is then constant
    e = (sim.vel[1, 0] - sim.vel[0, 0]) / speed_m_per_s
    ref = contact_theory.collision(cc.k_mean_n_per_m1p5, cc.m_eff_mean_kg, a, speed_m_per_s)
    return CollisionResult(
        speed_m_per_s=float(speed_m_per_s), restitution=float(e),
        restitution_reference=ref.restitution, contact_time_s=float(t_end - t_start),
        contact_time_reference_s=ref.contact_time_s, max_overlap_m=float(xi_max),
        max_overlap_reference_m=ref.max_overlap_m, dt_s=sim.dt, integrator=integrator,
        steps=steps)
