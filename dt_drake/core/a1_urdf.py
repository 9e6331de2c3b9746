"""Generate the A1 URDF from the constants in `dt_drake.core.a1` (nothing else is a source of numbers).

    python -m dt_drake.core.a1_urdf  # (re)writes models/a1/a1.urdf and models/a1/a1_full_collision.urdf

Model: floating `trunk`; per leg `{LEG}_hip` (abduction, axis x), `{LEG}_thigh` (axis y),
`{LEG}_calf` (knee, axis y) and `{LEG}_foot` (fixed to the calf at the foot-sphere centre).  Joints
are declared in a1.JOINT_NAMES order, each with a SimpleTransmission so Drake creates a
JointActuator `{joint}_motor` whose effort limit is the joint's `<limit effort>`.  No controller
gains are written: the diagram configures PD from its config.

Collision: "minimal" = the four foot spheres and the trunk box; "full" adds the hip cylinders and
thigh/calf boxes.  Every collision geometry carries Drake friction `a1.CONTACT_FRICTION`, and a
collision filter group holding every link ignores itself, so the robot never self-collides.
"""

from __future__ import annotations

import math
from pathlib import Path

from dt_drake.core import a1

MODELS_DIR = Path(__file__).resolve().parents[2] / "models" / "a1"  # the source checkout's models/a1
FILES = {"minimal": "a1.urdf", "full": "a1_full_collision.urdf"}
SELF_FILTER_GROUP = "a1_self"

_MATERIALS = {
    "trunk_grey": (0.25, 0.25, 0.28, 1.0),
    "hip_orange": (0.92, 0.45, 0.1, 1.0),
    "thigh_grey": (0.6, 0.6, 0.62, 1.0),
    "calf_black": (0.12, 0.12, 0.12, 1.0),
    "foot_rubber": (0.05, 0.05, 0.05, 1.0),
}

# Shape orientations (URDF cylinders run along z; the thigh/calf boxes' long x side runs along z).
_RPY_Y_AXIS = (math.pi / 2, 0.0, 0.0)  # cylinder axis along y
_RPY_X_TO_Z = (0.0, math.pi / 2, 0.0)  # box x side along z


def _f(x: float) -> str:
    """Shortest text that parses back to exactly the same double."""
    x = float(x)
    if x.is_integer() and abs(x) < 1e15:
        return str(int(x))  # also turns -0.0 into 0
    return repr(x)


def _v(xs) -> str:
    return " ".join(_f(x) for x in xs)


def _origin(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> str:
    return f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'


def _inertial(mass: float, com, inertia) -> str:
    ixx, ixy, ixz, iyy, iyz, izz = (_f(v) for v in inertia)
    return (
        "    <inertial>\n"
        f"      {_origin(com)}\n"
        f'      <mass value="{_f(mass)}"/>\n'
        f'      <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}"'
        f' iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>\n'
        "    </inertial>\n"
    )


def _shape(kind: str, dims) -> str:
    if kind == "box":
        return f'<box size="{_v(dims)}"/>'
    if kind == "cylinder":
        radius, length = dims
        return f'<cylinder radius="{_f(radius)}" length="{_f(length)}"/>'
    if kind == "sphere":
        (radius,) = dims
        return f'<sphere radius="{_f(radius)}"/>'
    raise ValueError(kind)


def _visual(name: str, kind: str, dims, material: str, xyz=(0.0, 0.0, 0.0),
            rpy=(0.0, 0.0, 0.0)) -> str:
    return (
        f'    <visual name="{name}">\n'
        f"      {_origin(xyz, rpy)}\n"
        f"      <geometry>{_shape(kind, dims)}</geometry>\n"
        f'      <material name="{material}"/>\n'
        "    </visual>\n"
    )


def _collision(name: str, kind: str, dims, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> str:
    mu = _f(a1.CONTACT_FRICTION)
    return (
        f'    <collision name="{name}">\n'
        f"      {_origin(xyz, rpy)}\n"
        f"      <geometry>{_shape(kind, dims)}</geometry>\n"
        "      <drake:proximity_properties>\n"
        f'        <drake:mu_dynamic value="{mu}"/>\n'
        f'        <drake:mu_static value="{mu}"/>\n'
        "      </drake:proximity_properties>\n"
        "    </collision>\n"
    )


def _link(name: str, body: str) -> str:
    return f'  <link name="{name}">\n{body}  </link>\n'


def _revolute(name: str, parent: str, child: str, xyz, axis, lower: float, upper: float) -> str:
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n'
        f"    {_origin(xyz)}\n"
        f'    <axis xyz="{_v(axis)}"/>\n'
        f'    <limit lower="{_f(lower)}" upper="{_f(upper)}" effort="{_f(a1.EFFORT_LIMIT)}" '
        f'velocity="{_f(a1.VELOCITY_LIMIT)}"/>\n'
        "  </joint>\n"
    )


def _transmission(joint: str) -> str:
    return (
        f'  <transmission name="{joint}_transmission" type="SimpleTransmission">\n'
        f'    <actuator name="{joint}_motor"/>\n'
        f'    <joint name="{joint}"/>\n'
        "    <mechanicalReduction>1</mechanicalReduction>\n"
        "  </transmission>\n"
    )


def _leg(leg: int, full: bool) -> tuple[list[str], list[str], list[str]]:
    """(links, joints, link names) of one leg."""
    name = a1.LEG_NAMES[leg]
    side = float(a1.LEG_SIDE[leg])
    hip_j, thigh_j, calf_j = (a1.JOINT_NAMES[3 * leg + k] for k in range(3))
    hip, thigh, calf, foot = (f"{name}_{part}" for part in ("hip", "thigh", "calf", "foot"))
    lo, hi = a1.Q_MIN[3 * leg : 3 * leg + 3], a1.Q_MAX[3 * leg : 3 * leg + 3]

    hip_com, hip_inertia = a1.hip_com_and_inertia(leg)
    thigh_com, thigh_inertia = a1.thigh_com_and_inertia(leg)
    thigh_mid = (0.0, 0.0, -a1.L_THIGH / 2)
    calf_mid = (0.0, 0.0, -a1.L_CALF / 2)

    hip_body = _inertial(a1.HIP_MASS, hip_com, hip_inertia)
    hip_body += _visual(f"{hip}_visual", "cylinder", a1.HIP_CYLINDER, "hip_orange", rpy=_RPY_Y_AXIS)
    thigh_body = _inertial(a1.THIGH_MASS, thigh_com, thigh_inertia)
    thigh_body += _visual(f"{thigh}_visual", "box", a1.THIGH_BOX, "thigh_grey", thigh_mid,
                          _RPY_X_TO_Z)
    calf_body = _inertial(a1.CALF_MASS, a1.CALF_COM, a1.CALF_INERTIA)
    calf_body += _visual(f"{calf}_visual", "box", a1.CALF_BOX, "calf_black", calf_mid, _RPY_X_TO_Z)
    if full:
        hip_body += _collision(f"{hip}_collision", "cylinder", a1.HIP_CYLINDER, rpy=_RPY_Y_AXIS)
        thigh_body += _collision(f"{thigh}_collision", "box", a1.THIGH_BOX, thigh_mid, _RPY_X_TO_Z)
        calf_body += _collision(f"{calf}_collision", "box", a1.CALF_BOX, calf_mid, _RPY_X_TO_Z)
    foot_body = _inertial(a1.FOOT_MASS, (0.0, 0.0, 0.0), a1.FOOT_INERTIA)
    foot_body += _visual(f"{foot}_visual", "sphere", (a1.FOOT_RADIUS,), "foot_rubber")
    foot_body += _collision(f"{foot}_collision", "sphere", (a1.FOOT_RADIUS,))

    links = [_link(hip, hip_body), _link(thigh, thigh_body), _link(calf, calf_body),
             _link(foot, foot_body)]
    joints = [
        _revolute(hip_j, a1.BASE_LINK, hip, a1.HIP_ORIGINS[leg], (1, 0, 0), lo[0], hi[0]),
        _revolute(thigh_j, hip, thigh, (0.0, side * a1.L_HIP, 0.0), (0, 1, 0), lo[1], hi[1]),
        _revolute(calf_j, thigh, calf, (0.0, 0.0, -a1.L_THIGH), (0, 1, 0), lo[2], hi[2]),
        f'  <joint name="{foot}_fixed" type="fixed">\n'
        f'    <parent link="{calf}"/>\n'
        f'    <child link="{foot}"/>\n'
        f"    {_origin((0.0, 0.0, -a1.L_CALF))}\n"
        "  </joint>\n",
    ]
    return links, joints, [hip, thigh, calf, foot]


def a1_urdf_text(collision: str = "minimal") -> str:
    """The A1 URDF as text; collision "minimal" (feet + trunk) or "full" (+ hips, thighs, calves).
    """
    if collision not in FILES:
        raise ValueError(f'collision must be "minimal" or "full", got {collision!r}')
    full = collision == "full"

    trunk = _inertial(a1.TRUNK_MASS, a1.TRUNK_COM, a1.TRUNK_INERTIA)
    trunk += _visual(f"{a1.BASE_LINK}_visual", "box", a1.TRUNK_BOX, "trunk_grey")
    trunk += _collision(f"{a1.BASE_LINK}_collision", "box", a1.TRUNK_BOX)
    links, joints, names = [_link(a1.BASE_LINK, trunk)], [], [a1.BASE_LINK]
    for leg in range(a1.NUM_LEGS):
        leg_links, leg_joints, leg_names = _leg(leg, full)
        links += leg_links
        joints += leg_joints
        names += leg_names

    materials = "".join(
        f'  <material name="{m}">\n    <color rgba="{_v(rgba)}"/>\n  </material>\n'
        for m, rgba in _MATERIALS.items()
    )
    transmissions = "".join(_transmission(j) for j in a1.JOINT_NAMES)
    members = "".join(f'    <drake:member link="{n}"/>\n' for n in names)
    self_filter = (
        f'  <drake:collision_filter_group name="{SELF_FILTER_GROUP}">\n'
        f"{members}"
        f'    <drake:ignored_collision_filter_group name="{SELF_FILTER_GROUP}"/>\n'
        "  </drake:collision_filter_group>\n"
    )
    header = (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by `python -m dt_drake.core.a1_urdf` from dt_drake/core/a1.py; "
        "do not edit by hand. -->\n"
        f"<!-- Unitree A1, {collision} collision geometry. -->\n"
        '<robot name="a1" xmlns:drake="http://drake.mit.edu">\n'
    )
    return (header + materials + "".join(links) + "".join(joints) + transmissions + self_filter
            + "</robot>\n")


def write_models(directory: Path = MODELS_DIR) -> list[Path]:
    """Write both variants into `directory`; returns the paths written."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for collision, filename in FILES.items():
        path = directory / filename
        path.write_text(a1_urdf_text(collision))
        paths.append(path)
    return paths


def main() -> None:
    for path in write_models():
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
