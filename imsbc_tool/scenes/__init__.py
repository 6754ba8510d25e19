"""Scenes: containers, packings and container motions, as data for the engine.

A scene returns arrays and engine value objects; it does not contain the time loop.
"""
from ..engine import ContactModel


def material_contact(material, stiffness_scale=1.0, hw_implicit=False, cs_implicit=False):
    """(ContactConstants, engine ContactModel) of ``material`` with Young's modulus softened
    by ``stiffness_scale``: the one way from a Material to the engine's contact law
    (``hw_implicit``, ``cs_implicit``: the tangential damping of either law taken
    semi-implicitly; a Fidelity's :meth:`~imsbc_tool.fidelity.Fidelity.contact_options`)."""
    constants = material.contact_constants(stiffness_scale)
    return constants, contact_model(constants, hw_implicit=hw_implicit,
                                    cs_implicit=cs_implicit)


def contact_model(constants, hw_implicit=False, cs_implicit=False):
    """Engine :class:`ContactModel` from a material's derived
    :class:`~imsbc_tool.material.ContactConstants` (the only bridge from Material to engine)."""
    return ContactModel(
        e_star_pa=constants.e_star_pa, young_modulus_pa=constants.young_modulus_pa,
        poisson_ratio=constants.poisson_ratio, damping_a_s=constants.damping_a_s,
        friction=constants.friction, tangential=constants.tangential,
        g_star_pa=constants.g_star_pa,
        shear_damping_n_s_per_m=constants.shear_damping_n_s_per_m or 0.0,
        rolling_friction=constants.rolling_friction, hw_implicit=hw_implicit,
        cs_implicit=cs_implicit)
