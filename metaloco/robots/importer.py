"""Importer: someone else's 12-DoF quadruped (MJCF or URDF) becomes a canonical metaloco model and RobotSpec.

The kinematic tree gives the floating base (the free joint's body, or the single root body, which gets one)
and four legs (chains of three hinges from the base); hip positions in the base frame tell front/rear and
left/right. Each joint is mapped to the canonical convention (SPEC 3) by its axis direction (sign) and by
the angle the model's zero pose has in canonical terms (zero offset), measured from the link vectors: hip
from the thigh axis's tilt about x, thigh from the thigh-to-knee vector, calf from the knee-to-foot vector.
The model keeps its own geometry and inertia; joint axes are flipped and joint ``ref`` set so its qpos is
the canonical angle, legs are reordered FR, FL, RR, RL, and the names, sensors, PD actuators, floor and
``home`` keyframe of the MJCF builder's contract are added, so the environment runs it unchanged. The
RobotSpec (for the reference motion) holds the measured lengths, positions and masses; link cross-sections
are approximated. Tendons, equality constraints, contact pairs/excludes, sensors, actuators and keyframes
of the source are dropped (lights and cameras stay, re-aimed at renamed bodies); robot geoms collide with the
floor only, as in generated robots. Joints damped less than the gains rule would damp them get the rule's
damping and armature, what the policy learned on; a massless root link in front of the trunk (vendor URDFs)
takes the trunk's mass, so the free joint's body is the one that weighs.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path

import mujoco
import numpy as np

from metaloco import JOINTS, LEGS, MetalocoError
from metaloco.robots.mjcf import ARENA_BYTES, contract_sensors, foot_region_site
from metaloco.robots.spec import KNEE_LAYOUTS, RobotSpec, load_robot, load_template

# What the importer accepts as a robot, far beyond real quadrupeds (0.5-150 kg, links of 0.05-0.6 m): the
# bounds catch unit mistakes and broken files, which would import as robots the physics cannot run.
MASS_RANGE = (0.1, 2000.0)  # kg, total
LINK_RANGE = (0.02, 5.0)  # m, thigh and calf lengths
_MIN_MASS = 1e-6  # kg: a link lighter than this is a frame, not a part
AXIS_TOLERANCE = 0.98  # |cos| between a joint axis and its canonical axis (about 11 degrees)
KNEE_ANGLE = -1.5
_FOOT_NAME = re.compile(r"foot|toe", re.IGNORECASE)
# Enum values as ints: compiled-model arrays hold numpy integers, which do not compare equal to the enums.
_FREE, _HINGE = int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_HINGE)
_SPHERE = int(mujoco.mjtGeom.mjGEOM_SPHERE)
_ACTUATOR_TAGS = {"general", "motor", "position", "velocity", "intvelocity", "damper", "cylinder", "muscle", "adhesion"}
# What a foot geom keeps when it moves onto its own body: contact softness, friction, looks, mass.
_FOOT_ATTRIBUTES = ("size", "friction", "condim", "solref", "solimp", "solmix", "priority", "margin", "gap", "rgba",
                    "material", "mass", "density", "contype", "conaffinity", "group", "fluid_ellipsoid", "fluid_coefs")


@dataclass
class ImportResult:
    spec: RobotSpec
    model: mujoco.MjModel
    xml: str
    mapping: dict


def _fail(path: Path, reason: str) -> MetalocoError:
    # One line: MuJoCo's messages span several ("...\nElement name 'x', id 3"), the CLI prints one error line.
    return MetalocoError(" ".join(f"cannot import {path.name}: {reason}".split()))


# ---- loading ------------------------------------------------------------------------------------------
def _load_spec(path: Path, primitives_only: bool, balance_inertia: bool) -> mujoco.MjSpec:
    if not path.is_file():
        raise MetalocoError(f"robot file not found: {path}")
    if path.suffix.lower() not in (".xml", ".mjcf", ".urdf"):
        raise MetalocoError(f"{path.name}: expected an MJCF (.xml) or URDF (.urdf) file")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as err:
        raise _fail(path, f"MuJoCo cannot parse it: {err}") from err
    # Keep fixed-joint links (URDF feet) as bodies: their names help find the feet.
    spec.compiler.fusestatic = False
    # Keyframes are replaced by the contract's ``home``; a stale one (sized for an older joint set) must not
    # stop the import.
    for key in list(spec.keys):
        spec.delete(key)
    if balance_inertia:  # CAD exports often break the triangle rule (A + B >= C) that MuJoCo enforces
        spec.compiler.balanceinertia = True
    mesh_dir = Path(spec.meshdir) if Path(spec.meshdir).is_absolute() else path.parent / spec.meshdir
    spec.meshdir = str(mesh_dir.resolve())
    missing = []
    for mesh in spec.meshes:
        name = Path(mesh.file).name if spec.strippath else mesh.file
        if mesh.file and not (mesh_dir / name).is_file():
            missing.append(name)
    if primitives_only:
        for geom in [g for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH]:
            spec.delete(geom)
        for mesh in list(spec.meshes):
            spec.delete(mesh)
    elif missing:
        raise _fail(path, f"mesh files not found in {mesh_dir}: {', '.join(sorted(set(missing)))}; import it with "
                          f"`metaloco robots import {path} --primitives-only` to use primitive collision shapes")
    return spec


def _compile(spec: mujoco.MjSpec, path: Path) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as err:
        text = str(err).lower()
        hint = ""
        if "mesh" in text:
            hint = f"; import it with `metaloco robots import {path} --primitives-only` to drop the meshes"
        elif "balanceinertia" in text or "a + b >= c" in text:
            hint = (f"; import it with `metaloco robots import {path} --balance-inertia` to let MuJoCo make such "
                    "inertias valid")
        raise _fail(path, f"MuJoCo cannot compile it: {err}{hint}") from err


# Compiled arrays a NaN or inf in the file reaches (MuJoCo compiles some of them without complaint).
_FINITE = {"body": ("pos", "quat", "ipos", "iquat", "mass", "inertia"), "jnt": ("pos", "axis", "range"),
           "geom": ("pos", "quat", "size"), "site": ("pos", "quat")}


def _check_finite(model: mujoco.MjModel, path: Path) -> None:
    names = {"body": model.body, "jnt": model.joint, "geom": model.geom, "site": model.site}
    for kind, fields in _FINITE.items():
        for field in fields:
            values = getattr(model, f"{kind}_{field}")
            bad = np.flatnonzero(~np.isfinite(values).all(axis=tuple(range(1, values.ndim))))
            if bad.size:
                what = "joint" if kind == "jnt" else kind
                raise _fail(path, f"{what} '{names[kind](int(bad[0])).name}' has a non-finite {field} (NaN or inf)")


def _name_everything(spec: mujoco.MjSpec) -> None:
    """Unnamed elements get names, so compiled ids map back to spec elements."""
    for kind, items in (("body", spec.bodies), ("joint", spec.joints), ("geom", spec.geoms), ("site", spec.sites)):
        for i, element in enumerate(items):
            if not element.name:
                element.name = f"_{kind}{i}"


# ---- analysis -------------------------------------------------------------------------------------------
def _subtree(model: mujoco.MjModel, root: int) -> list[int]:
    """Bodies of the subtree of ``root``, ``root`` included (MuJoCo numbers parents before children)."""
    inside = {root}
    for b in range(root + 1, model.nbody):
        if model.body_parentid[b] in inside:
            inside.add(b)
    return sorted(inside)


def _depth(model: mujoco.MjModel, body: int) -> int:
    d = 0
    while body:
        body, d = model.body_parentid[body], d + 1
    return d


def _is_ancestor(model: mujoco.MjModel, a: int, b: int) -> bool:
    """``a`` is ``b`` or one of its ancestors."""
    while b:
        if a == b:
            return True
        b = model.body_parentid[b]
    return a == b


def _find_base(model: mujoco.MjModel, path: Path) -> tuple[int, bool]:
    """(base body, whether it needs a free joint added)."""
    if model.nbody == 1:
        raise _fail(path, "it describes no bodies (an empty model)")
    free = [j for j in range(model.njnt) if model.jnt_type[j] == _FREE]
    if len(free) > 1:
        names = ", ".join(model.body(int(model.jnt_bodyid[j])).name for j in free)
        raise _fail(path, f"several floating bodies ({names}); keep only the robot in the file")
    if free:
        return int(model.jnt_bodyid[free[0]]), False
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    if len(roots) == 1 and model.body_jntnum[roots[0]] == 0:
        return roots[0], True
    if len(roots) == 1:
        joint = model.joint(int(model.body_jntadr[roots[0]])).name
        raise _fail(path, f"no floating base: no free joint, and the root body '{model.body(roots[0]).name}' is "
                          f"attached to the world by joint '{joint}'")
    raise _fail(path, f"no floating base: no free joint and {len(roots)} root bodies (one expected)")


def _lift_trunk(spec: mujoco.MjSpec, model: mujoco.MjModel, base: int) -> bool:
    """A massless root link holding the trunk by a fixed joint (vendor URDFs' ``base`` -> ``trunk``) takes over
    the trunk's mass and inertia: the body of the free joint must be the one that weighs, since the mass
    curriculum and the randomization scale that body. Returns whether the spec changed."""
    children = [b for b in range(base + 1, model.nbody) if model.body_parentid[b] == base]
    if model.body_mass[base] > _MIN_MASS or len(children) != 1:
        return False
    trunk = children[0]
    if model.body_jntnum[trunk] or model.body_mass[trunk] <= _MIN_MASS:
        return False
    rot, iquat = np.zeros(9), np.zeros(4)
    mujoco.mju_quat2Mat(rot, model.body_quat[trunk])
    mujoco.mju_mulQuat(iquat, model.body_quat[trunk], model.body_iquat[trunk])
    root, link = spec.body(model.body(base).name), spec.body(model.body(trunk).name)
    root.mass, root.inertia, root.iquat = float(model.body_mass[trunk]), model.body_inertia[trunk], iquat
    root.ipos = model.body_pos[trunk] + rot.reshape(3, 3) @ model.body_ipos[trunk]
    link.mass, link.inertia = 0.0, [0.0, 0.0, 0.0]
    for body in (root, link):
        body.fullinertia = [math.nan] * 6  # the principal inertia above is the one that counts
        body.explicitinertial = True
    return True


def _find_legs(model: mujoco.MjModel, base: int, path: Path) -> list[list[int]]:
    """Four chains of three hinge joints hanging from the base, each in tree order."""
    others = [j for j in range(model.njnt) if model.jnt_type[j] not in (_FREE, _HINGE)]
    if others:
        raise _fail(path, f"joint '{model.joint(others[0]).name}' is not a hinge; the template has hinges only")
    hinges = [j for j in range(model.njnt) if model.jnt_type[j] == _HINGE]
    if len(hinges) != 12:
        raise _fail(path, f"expected 12 leg hinge joints (4 legs x 3), found {len(hinges)}")
    groups: dict[int, list[int]] = {}
    for j in hinges:
        body = int(model.jnt_bodyid[j])
        if not _is_ancestor(model, base, body):
            raise _fail(path, f"hinge '{model.joint(j).name}' is not on the robot's base")
        top, b = body, body
        while b != base:  # the highest body on the path with a hinge starts the leg
            if model.body_jntnum[b]:
                top = b
            b = int(model.body_parentid[b])
        groups.setdefault(top, []).append(j)
    legs = [sorted(js, key=lambda j: (_depth(model, int(model.jnt_bodyid[j])), j)) for js in groups.values()]
    if len(legs) != 4 or any(len(js) != 3 for js in legs):
        sizes = ", ".join(str(len(js)) for js in legs)
        raise _fail(path, f"found {len(legs)} joint chains from the base ({sizes} joints); expected 4 legs of 3")
    for js in legs:
        bodies = [int(model.jnt_bodyid[j]) for j in js]
        if not (_is_ancestor(model, bodies[0], bodies[1]) and _is_ancestor(model, bodies[1], bodies[2])):
            raise _fail(path, f"joints {', '.join(model.joint(j).name for j in js)} do not form one chain")
    return legs


def _find_foot(model: mujoco.MjModel, calf_body: int, knee: np.ndarray, data: mujoco.MjData,
               path: Path) -> dict:
    """The foot of a leg: a foot/toe body, else a foot sphere geom, else a foot/toe site (world positions)."""
    bodies = _subtree(model, calf_body)
    spheres = [g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies
               and model.geom_type[g] == _SPHERE]
    named = [b for b in bodies[1:] if _FOOT_NAME.search(model.body(b).name) and model.body_jntnum[b] == 0]
    if named:
        body = min(named, key=lambda b: _depth(model, b))
        own = [g for g in spheres if model.geom_bodyid[g] == body]
        if own:
            return {"body": body, "geom": own[0], "pos": data.geom_xpos[own[0]].copy(),
                    "radius": float(model.geom_size[own[0], 0])}
        return {"body": body, "geom": None, "pos": data.xpos[body].copy(), "radius": None}
    if spheres:
        by_name = [g for g in spheres if _FOOT_NAME.search(model.geom(g).name)]
        geom = (by_name or sorted(spheres, key=lambda g: -np.linalg.norm(data.geom_xpos[g] - knee)))[0]
        body = int(model.geom_bodyid[geom])
        return {"body": body if body != calf_body and model.body_jntnum[body] == 0 else None, "geom": geom,
                "pos": data.geom_xpos[geom].copy(), "radius": float(model.geom_size[geom, 0])}
    sites = [s for s in range(model.nsite) if model.site_bodyid[s] in bodies and _FOOT_NAME.search(model.site(s).name)]
    if sites:
        return {"body": None, "geom": None, "pos": data.site_xpos[sites[0]].copy(), "radius": None,
                "site_body": int(model.site_bodyid[sites[0]]), "site_pos": model.site_pos[sites[0]].copy()}
    raise _fail(path, f"feet not found: below '{model.body(calf_body).name}' there is no foot/toe body or site "
                      "and no sphere geom")


def _rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _analyze_leg(model, data, joints, base_pos, base_rot, path) -> dict:
    """Canonical signs, zero angles and link geometry of one leg at the model's zero pose (base frame)."""
    def point(p):
        return base_rot.T @ (p - base_pos)

    anchors = [point(data.xanchor[j]) for j in joints]
    axes = [base_rot.T @ data.xaxis[j] for j in joints]
    names = [model.joint(j).name for j in joints]
    if abs(axes[0][0]) < AXIS_TOLERANCE:
        raise _fail(path, f"joint '{names[0]}' (first of its leg) should turn about the base x axis (abduction), "
                          f"its axis is {np.round(axes[0], 3).tolist()}")
    for k in (1, 2):
        if abs(axes[k][0]) > 1 - AXIS_TOLERANCE or abs(float(np.dot(axes[k], axes[1]))) < AXIS_TOLERANCE:
            raise _fail(path, f"joint '{names[k]}' should turn about the leg's y axis (like the thigh), its axis "
                              f"is {np.round(axes[k], 3).tolist()}")
    s_hip = 1.0 if axes[0][0] > 0 else -1.0
    s_thigh = 1.0 if axes[1][1] > 0 else -1.0
    y_leg = s_thigh * axes[1]
    s_calf = 1.0 if float(np.dot(axes[2], y_leg)) > 0 else -1.0
    hip0 = math.atan2(y_leg[2], y_leg[1])
    return {"anchors": anchors, "signs": (s_hip, s_thigh, s_calf), "hip0": hip0, "unrotate": _rot_x(-hip0)}


def _leg_angles(leg: dict, foot: np.ndarray) -> dict:
    """Thigh and calf zero angles and link lengths from the thigh-to-knee and knee-to-foot vectors."""
    p_h, p_t, p_c = leg["anchors"]
    v = leg["unrotate"] @ (p_c - p_t)
    w = leg["unrotate"] @ (foot - p_c)
    thigh0 = math.atan2(-v[0], -v[2])
    calf0 = _wrap(math.atan2(-w[0], -w[2]) - thigh0)
    return {"zero": (leg["hip0"], thigh0, calf0), "l1": math.hypot(v[0], v[2]), "l2": math.hypot(w[0], w[2]),
            "lateral": float((leg["unrotate"] @ (foot - p_h))[1]), "hip": p_h, "thigh_x": float(p_t[0])}


def _canonical_range(model, j: int, sign: float, zero: float) -> tuple[float, float] | None:
    if not model.jnt_limited[j]:
        return None
    lo, hi = sorted((sign * model.jnt_range[j, 0] + zero, sign * model.jnt_range[j, 1] + zero))
    return float(lo), float(hi)


# ---- import ------------------------------------------------------------------------------------------------
def import_robot(path: Path | str, kp: float | None = None, kd: float | None = None,
                 primitives_only: bool = False, balance_inertia: bool = False) -> ImportResult:
    """Map a 12-DoF quadruped MJCF/URDF onto the canonical convention and the MJCF builder's contract.

    Every refusal is a MetalocoError that names the problem; ``balance_inertia`` lets MuJoCo repair inertias
    that break its triangle rule (``compiler balanceinertia``)."""
    path = Path(path)
    if (kp is None) != (kd is None):
        raise MetalocoError("give both --kp and --kd, or neither (then they are scaled by the robot's mass)")
    if kp is not None and not (kp > 0 and kd >= 0):
        raise MetalocoError(f"gains must be kp > 0 and kd >= 0, got kp={kp}, kd={kd}")
    try:
        return _import(path, kp, kd, primitives_only, balance_inertia)
    except (ValueError, ArithmeticError, IndexError, KeyError) as err:
        # The checks in _import raise MetalocoErrors; this is content none of them foresaw. Still one line.
        raise _fail(path, f"unexpected content ({type(err).__name__}: {err}); please report this file") from err


def _import(path: Path, kp: float | None, kd: float | None, primitives_only: bool,
            balance_inertia: bool) -> ImportResult:
    spec = _load_spec(path, primitives_only, balance_inertia)
    _name_everything(spec)
    model = _compile(spec, path)
    _check_finite(model, path)
    base, add_free = _find_base(model, path)
    if _lift_trunk(spec, model, base):
        model = _compile(spec, path)
    legs = _find_legs(model, base, path)

    data = mujoco.MjData(model)
    hinge_adr = [int(model.jnt_qposadr[j]) for leg in legs for j in leg]
    data.qpos[:] = model.qpos0
    data.qpos[hinge_adr] = 0.0  # the model's own zero pose
    mujoco.mj_kinematics(model, data)
    base_pos, base_rot = data.xpos[base].copy(), data.xmat[base].reshape(3, 3).copy()

    found = []
    for joints in legs:
        leg = _analyze_leg(model, data, joints, base_pos, base_rot, path)
        foot = _find_foot(model, int(model.jnt_bodyid[joints[2]]), data.xanchor[joints[2]], data, path)
        leg.update(_leg_angles(leg, base_rot.T @ (foot["pos"] - base_pos)), joints=joints, foot=foot)
        for role, key in (("thigh", "l1"), ("calf", "l2")):
            if not LINK_RANGE[0] <= leg[key] <= LINK_RANGE[1]:
                raise _fail(path, f"implausible {role} length {leg[key]:.4g} m (knee and foot {LINK_RANGE[0]:g}-"
                                  f"{LINK_RANGE[1]:g} m from the joint above them expected; are the lengths in m?)")
        found.append(leg)
    hips = np.array([leg["hip"] for leg in found])
    centre = hips.mean(0)
    order = {}
    for leg in found:
        name = ("F" if leg["hip"][0] > centre[0] else "R") + ("R" if leg["hip"][1] < centre[1] else "L")
        if name in order:
            raise _fail(path, f"two legs sit at the {name} corner (hips at {np.round(hips, 3).tolist()})")
        order[name] = leg
    legs_by_name = [order[n] for n in LEGS]

    for leg in legs_by_name:
        leg["ranges"] = [_canonical_range(model, j, s, z) for j, s, z in zip(leg["joints"], leg["signs"], leg["zero"])]
        leg["ref"] = [s * float(model.qpos0[model.jnt_qposadr[j]]) + z
                      for j, s, z in zip(leg["joints"], leg["signs"], leg["zero"])]
        calf = leg["ranges"][2]
        bend = (calf[0] + calf[1]) / 2 if calf else leg["ref"][2]
        leg["knee"] = 1 if bend > 0.05 else -1
    layout = _layout(path, [leg["knee"] for leg in legs_by_name])

    mapping = _mapping(model, base, legs_by_name, add_free)
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", spec.modelname or path.stem).strip("_") or "robot"
    robot = _robot_spec(model, path, name, base, legs_by_name, kp, kd, layout)
    xml = _canonical_xml(spec, model, base, add_free, legs_by_name, robot, primitives_only)
    canonical = mujoco.MjModel.from_xml_string(xml)
    height = _stance_height(canonical, robot)
    xml = _with_keyframe(xml, robot, height)
    canonical = mujoco.MjModel.from_xml_string(xml)
    mapping["stance_height"] = height
    mapping["spec_nominal_height"] = robot.nominal_height
    return ImportResult(spec=robot, model=canonical, xml=xml, mapping=mapping)


def _mapping(model, base, legs, add_free) -> dict:
    out = {"base": model.body(base).name, "free_joint_added": add_free, "legs": {}}
    for name, leg in zip(LEGS, legs):
        foot = leg["foot"]
        foot_name = (model.body(foot["body"]).name if foot["body"] is not None
                     else model.geom(foot["geom"]).name if foot["geom"] is not None else "site")
        out["legs"][name] = {
            "joints": {model.joint(j).name: f"{name}_{role}_joint" for j, role in zip(leg["joints"], JOINTS)},
            "signs": [int(s) for s in leg["signs"]],
            "zero_offsets": [round(-s * z, 6) + 0.0 for s, z in zip(leg["signs"], leg["zero"])],
            "foot": foot_name,
        }
    return out


def _layout(path: Path, knees: list[int]) -> str:
    """The leg layout (``KNEE_LAYOUTS``) of knee directions in leg order; left and right legs must agree."""
    for name, layout in KNEE_LAYOUTS.items():
        if tuple(knees) == layout:
            return name
    words = ", ".join(f"{leg} {'forward' if k > 0 else 'backward'}" for leg, k in zip(LEGS, knees))
    raise _fail(path, f"left and right knees bend opposite ways ({words}); a layout has the front pair alike and "
                      f"the hind pair alike ({', '.join(KNEE_LAYOUTS)})")


def _mirrored_range(rng: tuple[float, float] | None, knee: int, role: str) -> tuple[float, float] | None:
    """A leg's canonical joint range in knees-back terms (a knees-forward leg's thigh and calf negated)."""
    if rng is None or role == "hip" or knee < 0:
        return rng
    return -rng[1], -rng[0]


def _robot_spec(model, path: Path, name: str, base: int, legs: list[dict], kp, kd, layout: str) -> RobotSpec:
    """Measured lengths, positions and masses; cross-sections and velocity limits scaled from Go1."""
    go1 = load_template("go1")
    l1 = float(np.mean([leg["l1"] for leg in legs]))
    l2 = float(np.mean([leg["l2"] for leg in legs]))
    total = float(model.body_subtreemass[0])
    # Far beyond real quadrupeds (0.5-150 kg): catches unit mistakes and broken files.
    if not MASS_RANGE[0] <= total <= MASS_RANGE[1]:
        raise _fail(path, f"implausible total mass {total:.4g} kg (a quadruped of {MASS_RANGE[0]:g}-{MASS_RANGE[1]:g} "
                          "kg expected; are the masses in kg?)")
    scale = (l1 + l2) / go1.leg_length

    def part(leg: dict, k: int) -> float:
        """Mass of the leg between joint k's body and the next one (the foot for the calf)."""
        bodies = [int(model.jnt_bodyid[j]) for j in leg["joints"]]
        nxt = bodies[k + 1] if k < 2 else leg["foot"]["body"]
        rest = model.body_subtreemass[nxt] if nxt is not None and nxt != bodies[k] else 0.0
        return float(model.body_subtreemass[bodies[k]] - rest)

    masses = [float(np.mean([part(leg, k) for leg in legs])) for k in range(3)]
    feet = [leg["foot"] for leg in legs]
    foot_mass = float(np.mean([model.body_subtreemass[f["body"]] if f["body"] is not None else 0.0 for f in feet]))
    radius = float(np.mean([f["radius"] or go1.foot_radius * scale for f in feet]))
    if not 0 < radius <= 0.5 * l2:
        raise _fail(path, f"implausible foot radius {radius:.4g} m for a calf of {l2:.4g} m (at most half of it)")
    base_mass = total - 4 * (sum(masses) + foot_mass)
    friction = [float(model.geom_friction[f["geom"], 0]) for f in feet if f["geom"] is not None]
    ranges = {}
    for k, role in enumerate(JOINTS):
        known = [_mirrored_range(leg["ranges"][k], leg["knee"], role) for leg in legs
                 if leg["ranges"][k] is not None]
        lo, hi = (max(r[0] for r in known), min(r[1] for r in known)) if known else (-math.pi, math.pi)
        ranges[role] = (lo, hi) if lo < hi else (min(r[0] for r in known), max(r[1] for r in known))
    knee = min(max(KNEE_ANGLE, ranges["calf"][0] + 0.05), ranges["calf"][1] - 0.05)
    torque = []
    for k in range(3):
        limits = [_torque_limit(model, leg["joints"][k]) for leg in legs]
        torque.append(float(np.mean(limits)) if all(limits) else None)
    dofs = [[int(model.jnt_dofadr[leg["joints"][k]]) for leg in legs] for k in range(3)]
    hips = np.abs(np.array([leg["hip"] for leg in legs]))
    robot = RobotSpec(
        name=name, template="imported", base_size=_inertia_box(model, base),
        base_mass=base_mass,
        # Forward: the thigh joint's, which the stance foot sits under (the abduction axis runs along x anyway).
        hip_position=(float(np.mean([abs(leg["thigh_x"]) for leg in legs])), float(hips[:, 1].mean())),
        hip_mass=max(masses[0], 1e-3), hip_radius=go1.hip_radius * scale, hip_width=go1.hip_width * scale,
        hip_offset=float(np.mean([abs(leg["lateral"]) for leg in legs])),
        thigh_size=(go1.thigh_size[0] * scale, go1.thigh_size[1] * scale, l1), thigh_mass=max(masses[1], 1e-3),
        calf_size=(go1.calf_size[0] * scale, go1.calf_size[1] * scale, l2), calf_mass=max(masses[2], 1e-3),
        foot_radius=radius, foot_mass=foot_mass, foot_friction=float(np.mean(friction)) if friction else 0.8,
        joint_range=ranges, knee_angle=knee, kp=1.0, kd=0.0,
        torque_limit=tuple(t or 0.0 for t in torque), velocity_limit=go1.velocity_limit,
        joint_damping=tuple(float(model.dof_damping[d].mean()) for d in dofs),
        joint_armature=float(np.mean([model.dof_armature[d].mean() for d in dofs])),
        sources=f"imported from {path}", layout=layout,
    )
    from metaloco.robots.generator import scale_gains

    scaled = scale_gains(robot, go1)
    # The policy learned on joints damped by the gains rule (without it, a model's nominal 0.01 N m s/rad left
    # the shipped policy tracking speed 3-4x worse); joints damped less get the rule's damping and armature.
    robot = replace(robot, kp=kp if kp is not None else scaled.kp, kd=kd if kd is not None else scaled.kd,
                    torque_limit=tuple(t if t else s for t, s in zip(robot.torque_limit, scaled.torque_limit)),
                    joint_damping=tuple(max(d, s) for d, s in zip(robot.joint_damping, scaled.joint_damping)),
                    joint_armature=max(robot.joint_armature, scaled.joint_armature))
    robot.validate()
    return robot


def _torque_limit(model: mujoco.MjModel, joint: int) -> float | None:
    """The joint's torque limit from its actuator (force range, or control range times gear) or the joint."""
    for a in range(model.nu):
        if model.actuator_trntype[a] != int(mujoco.mjtTrn.mjTRN_JOINT) or model.actuator_trnid[a, 0] != joint:
            continue
        if model.actuator_forcelimited[a]:
            return float(np.abs(model.actuator_forcerange[a]).max())
        if model.actuator_biastype[a] == int(mujoco.mjtBias.mjBIAS_NONE) and model.actuator_ctrllimited[a]:
            return float(np.abs(model.actuator_ctrlrange[a]).max() * abs(model.actuator_gear[a, 0]))
    if model.jnt_actfrclimited[joint]:
        return float(np.abs(model.jnt_actfrcrange[joint]).max())
    return None


def _inertia_box(model: mujoco.MjModel, body: int) -> tuple[float, float, float]:
    """Sides of the uniform box with the body's mass and principal inertia (what MuJoCo draws as inertia)."""
    m = max(float(model.body_mass[body]), 1e-9)
    ix, iy, iz = (float(v) for v in model.body_inertia[body])
    sides = [math.sqrt(max(6.0 * (b + c - a) / m, 1e-6)) for a, b, c in ((ix, iy, iz), (iy, ix, iz), (iz, ix, iy))]
    return sides[0], sides[1], sides[2]


def _canonical_xml(spec: mujoco.MjSpec, model: mujoco.MjModel, base: int, add_free: bool, legs: list[dict],
                   robot: RobotSpec, primitives_only: bool) -> str:
    """Rename, re-axis and re-zero the source in place, then add the builder's contract (SPEC 12) as MJCF."""
    angle = 180.0 / math.pi if spec.compiler.degree else 1.0
    roles = {("body", base): "base"}
    for leg_name, leg in zip(LEGS, legs):
        for j, role in zip(leg["joints"], JOINTS):
            roles[("joint", j)] = f"{leg_name}_{role}_joint"
            roles.setdefault(("body", int(model.jnt_bodyid[j])), f"{leg_name}_{role}")
    free = [j for j in range(model.njnt) if model.jnt_type[j] == _FREE]
    if free:
        roles[("joint", free[0])] = "root"
    # Handles first (by the source's names), then every canonical name is cleared from the source and assigned.
    handles = {key: getattr(spec, key[0])(getattr(model, key[0])(key[1]).name) for key in roles}
    feet = [_foot_handles(spec, model, leg["foot"]) for leg in legs]
    links = {b: spec.body(model.body(b).name) for b in _subtree(model, base)}
    # Lights and cameras aimed at a body hold its name: keep the body, to re-aim them once names change.
    aimed = [(item, spec.body(item.targetbody)) for item in (*spec.lights, *spec.cameras) if item.targetbody]
    taken = set(roles.values()) | {"floor", "imu"} | {f"{n}_foot{s}" for n in LEGS for s in ("", "_site", "_region")}
    for items in (spec.bodies, spec.joints, spec.geoms, spec.sites):
        for element in items:
            if element.name in taken:
                element.name = f"{element.name}_src"
    for key, element in handles.items():
        element.name = roles[key]
    base_body = handles[("body", base)]
    if add_free:
        base_body.add_freejoint(name="root")
    base_body.add_site(name="imu")
    for leg_name, leg, foot in zip(LEGS, legs, feet):
        for j, sign, ref, rng in zip(leg["joints"], leg["signs"], leg["ref"], leg["ranges"]):
            joint = handles[("joint", j)]
            joint.axis = [sign * a for a in joint.axis]
            joint.ref = ref * angle
            if rng is not None:
                joint.range = [rng[0] * angle, rng[1] * angle]
        for joint, damping in zip((handles[("joint", j)] for j in leg["joints"]), robot.joint_damping):
            _floor_damping(joint, damping, robot.joint_armature)
        _place_foot(spec, leg_name, foot, robot.foot_radius)
    if primitives_only:
        _add_inertia_boxes(model, links)
    floor = None
    for geom in spec.geoms:
        if geom.parent.name == spec.worldbody.name:
            if floor is None and geom.type == mujoco.mjtGeom.mjGEOM_PLANE:
                floor, geom.name = geom, "floor"
            geom.contype, geom.conaffinity = 1, 2
        elif geom.contype or geom.conaffinity:
            geom.contype, geom.conaffinity = 2, 1
    spec.option.timestep = 0.005
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.memory = ARENA_BYTES
    spec.modelname = robot.name
    # They name the source's joints and bodies (or fix its qpos size); the contract's own are added below.
    for items in (spec.actuators, spec.sensors, spec.keys, spec.tendons, spec.equalities, spec.pairs, spec.excludes):
        for element in list(items):
            spec.delete(element)
    for item, body in aimed:
        item.targetbody = body.name
    root = ET.fromstring(spec.to_xml())
    # MuJoCo keeps one actuator default per class whatever the element, so the source's (its actuators are
    # gone) would reach the PD actuators added below: a default ctrlrange, gear or bias changes them.
    for default in root.iter("default"):
        for element in [e for e in default if e.tag in _ACTUATOR_TAGS]:
            default.remove(element)
    world = root.find("worldbody")
    if floor is None:
        asset = root.find("asset")
        if asset is None:
            asset = ET.SubElement(root, "asset")
        ET.SubElement(asset, "texture", name="floor_grid", type="2d", builtin="checker", rgb1=".25 .3 .35",
                      rgb2=".35 .4 .45", width="256", height="256")
        ET.SubElement(asset, "material", name="floor_grid", texture="floor_grid", texrepeat="8 8", reflectance="0.1")
        world.insert(0, ET.Element("geom", name="floor", type="plane", size="0 0 0.05", material="floor_grid",
                                   contype="1", conaffinity="2"))
    if world.find("light") is None:
        world.insert(1, ET.Element("light", name="sun", pos="0 0 4", dir="0 0 -1", directional="true"))
    _sort_legs(root)
    actuators = ET.SubElement(root, "actuator")
    for leg_name in LEGS:
        for k, role in enumerate(JOINTS):
            t = robot.torque_limit[k]
            ET.SubElement(actuators, "position", name=f"{leg_name}_{role}", joint=f"{leg_name}_{role}_joint",
                          kp=f"{robot.kp:.6g}", kv=f"{robot.kd:.6g}", forcerange=f"{-t:.6g} {t:.6g}",
                          forcelimited="true")  # explicit: the source may compile with autolimits off
    for body in root.iter("body"):  # the foot region sits on the foot site, the foot sphere's centre
        for site in list(body.findall("site")):
            leg_name = site.get("name", "").removesuffix("_foot_site")
            if leg_name in LEGS and site.get("name") == f"{leg_name}_foot_site":
                region = ET.SubElement(body, "site", foot_region_site(leg_name, robot.foot_radius))
                if site.get("pos"):
                    region.set("pos", site.get("pos"))
    sensors = ET.SubElement(root, "sensor")
    for tag, attrs in contract_sensors():
        ET.SubElement(sensors, tag, attrs)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _floor_damping(joint: mujoco.MjsJoint, damping: float, armature: float) -> None:
    """Raise the joint's damping and armature to at least these (``_robot_spec``: what the policy learned on)."""
    if np.ndim(joint.damping):  # MuJoCo 4: coefficients of a polynomial in velocity, the first is linear
        joint.damping = [max(joint.damping[0], damping), *joint.damping[1:]]
    else:
        joint.damping = max(joint.damping, damping)
    joint.armature = max(joint.armature, armature)


def _foot_handles(spec: mujoco.MjSpec, model: mujoco.MjModel, foot: dict) -> dict:
    """The spec elements a foot is made of, looked up by the source's names."""
    out = dict(foot)
    if foot["geom"] is not None:
        g = foot["geom"]
        out.update(geom=spec.geom(model.geom(g).name), geom_pos=model.geom_pos[g].copy(),
                   geom_body=spec.body(model.body(int(model.geom_bodyid[g])).name))
    if foot["body"] is not None:
        out["body"] = spec.body(model.body(foot["body"]).name)
    if "site_body" in foot:
        out["site_body"] = spec.body(model.body(foot["site_body"]).name)
    return out


def _place_foot(spec: mujoco.MjSpec, leg: str, foot: dict, radius: float) -> None:
    """Give the leg a joint-free body ``{leg}_foot`` holding the foot sphere and the site ``{leg}_foot_site``."""
    sphere = mujoco.mjtGeom.mjGEOM_SPHERE
    if foot["body"] is not None:
        body = foot["body"]
        body.name = f"{leg}_foot"
        if foot["geom"] is not None:
            foot["geom"].name = f"{leg}_foot"
            body.add_site(name=f"{leg}_foot_site", pos=foot["geom_pos"])
        else:
            body.add_geom(name=f"{leg}_foot", type=sphere, size=[radius, 0, 0], contype=2, conaffinity=1)
            body.add_site(name=f"{leg}_foot_site")
        return
    if foot["geom"] is not None:
        old = foot["geom"]
        body = foot["geom_body"].add_body(name=f"{leg}_foot", pos=foot["geom_pos"])
        geom = body.add_geom(name=f"{leg}_foot", type=sphere)
        # MuJoCo releases add and drop geom attributes (4.x has no solmix): copy those this one has.
        for attr in _FOOT_ATTRIBUTES:
            if hasattr(old, attr):
                setattr(geom, attr, getattr(old, attr))
        spec.delete(old)
    else:
        body = foot["site_body"].add_body(name=f"{leg}_foot", pos=foot["site_pos"])
        body.add_geom(name=f"{leg}_foot", type=sphere, size=[radius, 0, 0], contype=2, conaffinity=1)
    body.add_site(name=f"{leg}_foot_site")


def _add_inertia_boxes(model: mujoco.MjModel, links: dict) -> None:
    """Without meshes, links left with no collision geom get their inertia box, so falls still touch the floor."""
    for b, body in links.items():
        colliding = [g for g in range(model.ngeom) if model.geom_bodyid[g] == b
                     and (model.geom_contype[g] or model.geom_conaffinity[g])]
        if colliding or model.body_mass[b] <= 0 or _FOOT_NAME.search(model.body(b).name):
            continue
        half = [s / 2 for s in _inertia_box(model, b)]
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=half, pos=model.body_ipos[b], quat=model.body_iquat[b],
                      mass=0, contype=2, conaffinity=1, rgba=[0.6, 0.6, 0.6, 1])


def _sort_legs(root: ET.Element) -> None:
    """Reorder bodies so the leg joints come out FR, FL, RR, RL in MuJoCo's depth-first numbering."""
    rank = {f"{leg}_hip_joint": i for i, leg in enumerate(LEGS)}

    def key(body: ET.Element) -> int:
        return min((rank[j.get("name")] for j in body.iter("joint") if j.get("name") in rank), default=len(LEGS))

    def visit(element: ET.Element) -> None:
        children = list(element)
        bodies = [c for c in children if c.tag == "body"]
        ordered = iter(sorted(bodies, key=key))
        for child in bodies:
            element.remove(child)
        slots = [i for i, c in enumerate(children) if c.tag == "body"]
        for i in slots:
            element.insert(i, next(ordered))
        for body in bodies:
            visit(body)

    for base in root.iter("body"):
        if base.get("name") == "base":
            visit(base)
            return


def _stance_height(model: mujoco.MjModel, robot: RobotSpec) -> float:
    """Base height that puts the lowest foot sphere of the stance pose on the ground (base level)."""
    data = mujoco.MjData(model)
    data.qpos[:7] = (0, 0, 0, 1, 0, 0, 0)
    data.qpos[7:19] = robot.stance_pose
    mujoco.mj_kinematics(model, data)
    bottoms = [data.geom_xpos[model.geom(f"{leg}_foot").id, 2] - model.geom_size[model.geom(f"{leg}_foot").id, 0]
               for leg in LEGS]
    return float(-min(bottoms))


def _with_keyframe(xml: str, robot: RobotSpec, height: float) -> str:
    root = ET.fromstring(xml)
    pose = " ".join(f"{q:.6g}" for q in robot.stance_pose)
    keyframe = ET.SubElement(root, "keyframe")
    ET.SubElement(keyframe, "key", name="home", qpos=f"0 0 {height:.6g} 1 0 0 0 {pose}", ctrl=pose)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def load_robot_model(path: Path | str) -> tuple[RobotSpec, mujoco.MjModel]:
    """A robot for simulation: a template name, a metaloco robot .json/.xml, or any MJCF/URDF (imported)."""
    from metaloco.robots.mjcf import build_model

    robot, source = _robot_source(path)
    if isinstance(source, ImportResult):
        return robot, source.model
    return robot, build_model(robot) if source is None else mujoco.MjModel.from_xml_path(str(source))


def load_robot_spec(path: Path | str) -> tuple[RobotSpec, mujoco.MjSpec]:
    """As ``load_robot_model``, the model as an MjSpec still to compile (to edit its floor: terrain scenes)."""
    from metaloco.robots.mjcf import robot_xml

    robot, source = _robot_source(path)
    if isinstance(source, ImportResult):
        return robot, mujoco.MjSpec.from_string(source.xml)
    if source is None:
        return robot, mujoco.MjSpec.from_string(robot_xml(robot))
    return robot, mujoco.MjSpec.from_file(str(source))


def _robot_source(path: Path | str) -> tuple[RobotSpec, Path | ImportResult | None]:
    """The robot at ``path`` and where its model comes from: None (the MJCF builder), an imported robot's canonical
    MJCF file, or an import of any MJCF/URDF."""
    from metaloco.robots.spec import template_names

    text = str(path)
    p = Path(text)
    if text in template_names() or p.suffix == ".json":
        return load_robot(text), None
    if p.suffix == ".xml" and p.with_suffix(".json").is_file():
        robot = load_robot(p.with_suffix(".json"))
        # an imported robot's own geometry lives in its XML; a generated robot's is rebuilt from its parameters
        return robot, p if robot.template == "imported" else None
    result = import_robot(p)
    return result.spec, result


def write_imported(result: ImportResult, out: Path | str) -> dict:
    """Write ``out/<name>.xml`` (canonical MJCF) and ``out/<name>.json`` (RobotSpec), each atomically."""
    import json
    import os

    out = Path(out)
    out.mkdir(exist_ok=True)
    files = {"xml": out / f"{result.spec.name}.xml", "json": out / f"{result.spec.name}.json"}
    texts = {"xml": result.xml, "json": json.dumps(result.spec.to_dict(), indent=2) + "\n"}
    for kind, path in files.items():
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(texts[kind])
        os.replace(tmp, path)
    return {kind: str(path) for kind, path in files.items()}
