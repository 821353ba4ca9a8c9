"""Built-in quantities: τ, ρ, det M, the pose variables, T and the wrench.

Each point evaluator reads a :class:`critera.kinematics.PointContext`, each
interval evaluator a :class:`critera.kinematics.IntervalContext`; both use the
contexts' cached intermediates.
"""

from critera.kinematics import WRENCH_NAMES
from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import Quantity

_POSE = (
    ("x", (), "mm", "tool-centre position x"),
    ("y", (), "mm", "tool-centre position y"),
    ("z", (), "mm", "tool-centre position z"),
    ("psi", ("p",), "rad", "Euler angle ψ (precession)"),
    ("theta", ("t",), "rad", "Euler angle θ (nutation, tool tilt)"),
    ("phi", ("f",), "rad", "Euler angle φ (the free rotation)"),
)


def _leg(i):
    return Quantity(
        f"tau{i + 1}",
        point=lambda ctx: ctx.tau[:, i],
        interval=lambda ictx: ictx.tau[:, i],
        description=f"force in leg {i + 1} balancing the wrench",
        unit="N",
    ), Quantity(
        f"rho{i + 1}",
        point=lambda ctx: ctx.rho[:, i],
        interval=lambda ictx: ictx.rho[:, i],
        description=f"length of leg {i + 1}",
        unit="mm",
    )


def _pose(name, aliases, unit, doc):
    return Quantity(
        name,
        point=lambda ctx: ctx.pose[name],
        interval=lambda ictx: ictx.pose[name],
        description=doc,
        aliases=aliases,
        unit=unit,
    )


def _wrench(k, name):
    return Quantity(
        name,
        point=lambda ctx: ctx.wrench[:, k],
        interval=lambda ictx: ictx.wrench[k],
        description=f"external wrench component {name} (base frame, moments about C)",
    )


@hookimpl
def register_quantities(register):
    for i in range(6):
        for q in _leg(i):
            register(q)
    register(Quantity("det", point=lambda ctx: ctx.det, interval=lambda ictx: ictx.det,
                      description="det M, the determinant of the semi-inverse Jacobian"))
    for name, aliases, unit, doc in _POSE:
        register(_pose(name, aliases, unit, doc))
    register(Quantity("T", point=lambda ctx: ctx.T, interval=lambda ictx: ictx.T,
                      description="time along the trajectory"))
    for k, name in enumerate(WRENCH_NAMES):
        register(_wrench(k, name))
