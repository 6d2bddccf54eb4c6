"""The robot description (a template or a generated robot) as a typed record, and how to load one."""

from __future__ import annotations

import functools
import json
import math
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path

from metaloco import LEGS, MetalocoError

KNEE_LAYOUTS: dict[str, tuple[int, int, int, int]] = {
    "back": (-1, -1, -1, -1),  # every knee points backward (Unitree, Spot): the canonical layout
    "forward": (1, 1, 1, 1),
    "facing": (-1, -1, 1, 1),  # front knees back, hind knees forward: facing each other (ANYmal)
    "apart": (1, 1, -1, -1),
}
"""Each leg's knee direction, legs FR, FL, RR, RL: -1 backward, +1 forward.

The canonical joint convention (SPEC 3) is the same for every layout: hip abduction about base x, thigh and calf
about the leg's y axis, zero angles with the leg straight down, a positive thigh angle swinging the foot backward.
A knee that points forward bends with a positive calf angle, one that points backward with a negative one, so a
leg's pose says its layout and no flag is needed in the observation. Knees-forward legs are the mirror image of
knees-back ones in the leg's sagittal plane: their stance pose, joint ranges and action offset are the knees-back
ones with thigh and calf negated (``mirror``). No sign flip maps one layout onto the other for the policy (a
mirrored leg would sweep its foot forward where a knees-back leg sweeps it back, so walking forward would look
like walking backward to it); the policy learns each layout from what it sees, as it learns each morphology."""


def mirror(knee: int) -> int:
    """+1 for a knees-back leg, -1 for a knees-forward one: the factor on its thigh and calf angles."""
    return -knee


@dataclass(frozen=True)
class RobotSpec:
    """Everything needed to build one 12-DoF quadruped of the template family (SPEC 4).

    Lengths in metres, masses in kg. ``hip_position`` is the front-left hip joint on the base (x, y); the
    other legs mirror it. Link ``size`` is ``[l_x, l_y, l_z]`` with ``l_z`` the link's length. ``knee_angle``
    and ``joint_range`` are a knees-back leg's; ``layout`` (``KNEE_LAYOUTS``) says which legs have them mirrored.
    """

    name: str
    template: str
    base_size: tuple[float, float, float]
    base_mass: float
    hip_position: tuple[float, float]
    hip_mass: float
    hip_radius: float
    hip_width: float
    hip_offset: float
    thigh_size: tuple[float, float, float]
    thigh_mass: float
    calf_size: tuple[float, float, float]
    calf_mass: float
    foot_radius: float
    foot_mass: float
    foot_friction: float
    joint_range: dict[str, tuple[float, float]]
    knee_angle: float
    kp: float
    kd: float
    torque_limit: tuple[float, float, float]
    velocity_limit: tuple[float, float, float]
    joint_damping: tuple[float, float, float]
    joint_armature: float
    seed: int | None = None
    index: int | None = None
    scales: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    sources: str = ""
    layout: str = "back"

    # ---- derived quantities -------------------------------------------------------------------
    @property
    def thigh_length(self) -> float:
        return self.thigh_size[2]

    @property
    def calf_length(self) -> float:
        return self.calf_size[2]

    @property
    def leg_length(self) -> float:
        return self.thigh_length + self.calf_length

    @property
    def total_mass(self) -> float:
        return self.base_mass + 4 * (self.hip_mass + self.thigh_mass + self.calf_mass + self.foot_mass)

    @property
    def stance_thigh_angle(self) -> float:
        """Thigh angle that puts the foot under the thigh joint for the nominal knee angle (SPEC 4)."""
        l1, l2, c = self.thigh_length, self.calf_length, self.knee_angle
        return math.atan2(-l2 * math.sin(c), l1 + l2 * math.cos(c))

    @property
    def knees(self) -> tuple[int, int, int, int]:
        """Each leg's knee direction (``KNEE_LAYOUTS``)."""
        return KNEE_LAYOUTS[self.layout]

    @property
    def stance_pose(self) -> tuple[float, ...]:
        """Joint angles of the stance, 12 values in leg order FR, FL, RR, RL x (hip, thigh, calf)."""
        t, c = self.stance_thigh_angle, self.knee_angle
        return tuple(v for k in self.knees for v in (0.0, mirror(k) * t, mirror(k) * c))

    def leg_joint_range(self, leg: int) -> dict[str, tuple[float, float]]:
        """Joint ranges of leg ``leg`` (LEGS index): ``joint_range``, mirrored for a knees-forward leg."""
        if mirror(self.knees[leg]) > 0:
            return dict(self.joint_range)
        (tl, th), (cl, ch) = self.joint_range["thigh"], self.joint_range["calf"]
        return {"hip": self.joint_range["hip"], "thigh": (-th, -tl), "calf": (-ch, -cl)}

    @property
    def nominal_height(self) -> float:
        """Base height of the stance pose with the feet (sphere bottoms) on flat ground."""
        l1, l2, t, c = self.thigh_length, self.calf_length, self.stance_thigh_angle, self.knee_angle
        return l1 * math.cos(t) + l2 * math.cos(t + c) + self.foot_radius

    @property
    def base_com_x(self) -> float:
        """Forward offset of the trunk's centre of mass that puts the robot's centre of mass over the centre
        of its feet at the stance pose. With knees pointing backward the legs' mass sits behind the hips;
        real robots are built balanced (Go1's trunk COM is 2 cm forward), and a generated robot with heavy
        legs on a light trunk would otherwise not stand on its own PD. Kept inside the middle 80% of the trunk.
        """
        l1, l2, t, c = self.thigh_length, self.calf_length, self.stance_thigh_angle, self.knee_angle
        # a knees-forward leg's mass sits ahead of its hip as far as a knees-back one's sits behind
        legs_moment = sum(mirror(k) for k in self.knees) * (self.thigh_mass * (-0.5 * l1 * math.sin(t))
                                                            + self.calf_mass * (-l1 * math.sin(t)
                                                                                - 0.5 * l2 * math.sin(t + c)))
        limit = 0.4 * self.base_size[0]
        return min(max(-legs_moment / self.base_mass, -limit), limit)

    @property
    def swing_height(self) -> float:
        """Apex of the reference swing: proportional to leg length, 0.08 m for Go1 (SPEC 6)."""
        return 0.08 / 0.426 * self.leg_length

    def hip_positions(self) -> list[tuple[float, float, float]]:
        """Hip (abduction) joint positions on the base, in leg order."""
        x, y = self.hip_position
        return [(sx * x, sy * y, 0.0) for sx, sy in leg_signs()]

    def foot_stance_positions(self) -> list[tuple[float, float, float]]:
        """Foot centres in the base frame at the stance pose: under each thigh joint."""
        z = -(self.nominal_height - self.foot_radius)
        return [(hx, hy + sy * self.hip_offset, z) for (hx, hy, _), (_, sy) in zip(self.hip_positions(), leg_signs())]

    @property
    def support_ratios(self) -> tuple[float, float]:
        """Stance height over half the wheelbase and over half the track (feet at the stance pose): how tall the
        robot stands over the line of two feet that a bound (the front or hind pair) and a pace (one side) leave
        under it. The templates: Go1 1.78 / 2.64, Aliengo 1.64 / 2.93; Spot's and ANYmal-C's public descriptions
        about 1.5-1.6 / 2.8-2.9 (``robot_facts``' stance heights and hip offsets)."""
        feet = self.foot_stance_positions()
        half_wheelbase = sum(abs(x) for x, _, _ in feet) / len(feet)
        half_track = sum(abs(y) for _, y, _ in feet) / len(feet)
        return self.nominal_height / half_wheelbase, self.nominal_height / half_track

    # ---- serialization ----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d = asdict(self)
        d["derived"] = {
            "total_mass": self.total_mass,
            "leg_length": self.leg_length,
            "stance_pose": list(self.stance_pose),
            "nominal_height": self.nominal_height,
            "swing_height": self.swing_height,
        }
        return d

    @classmethod
    def from_dict(cls, d: dict) -> RobotSpec:
        d = {k: v for k, v in d.items() if k != "derived"}
        try:
            for key in ("base_size", "hip_position", "thigh_size", "calf_size", "torque_limit", "velocity_limit",
                        "joint_damping"):
                d[key] = tuple(float(v) for v in d[key])
            d["joint_range"] = {k: (float(v[0]), float(v[1])) for k, v in d["joint_range"].items()}
            d["scales"] = {k: tuple(float(x) for x in v) for k, v in d.get("scales", {}).items()}
            spec = cls(**d)
        except (KeyError, TypeError, ValueError, IndexError) as err:
            raise MetalocoError(f"robot parameters are incomplete or malformed: {err}") from err
        spec.validate()
        return spec

    def validate(self) -> None:
        positive = {
            "base_mass": self.base_mass, "hip_mass": self.hip_mass, "thigh_mass": self.thigh_mass,
            "calf_mass": self.calf_mass, "foot_radius": self.foot_radius, "kp": self.kp,
            "thigh length": self.thigh_length, "calf length": self.calf_length,
        }
        for name, value in positive.items():
            if not (value > 0 and math.isfinite(value)):
                raise MetalocoError(f"robot '{self.name}': {name} must be positive, got {value}")
        if set(self.joint_range) != {"hip", "thigh", "calf"}:
            raise MetalocoError(f"robot '{self.name}': joint_range needs hip, thigh and calf")
        lo, hi = self.joint_range["calf"]
        if not lo <= self.knee_angle <= hi:
            raise MetalocoError(f"robot '{self.name}': knee angle {self.knee_angle} outside calf range {lo}..{hi}")
        if self.layout not in KNEE_LAYOUTS:
            raise MetalocoError(f"robot '{self.name}': unknown leg layout '{self.layout}'; known: "
                                f"{', '.join(KNEE_LAYOUTS)}")


def leg_signs() -> list[tuple[int, int]]:
    """(front +1 / rear -1, left +1 / right -1) for each leg in LEGS order."""
    return [(1 if leg[0] == "F" else -1, 1 if leg[1] == "L" else -1) for leg in LEGS]


def template_names() -> list[str]:
    files = resources.files("metaloco.robots").joinpath("templates")
    return sorted(p.name[: -len(".json")] for p in files.iterdir() if p.name.endswith(".json"))


def load_template(name: str) -> RobotSpec:
    """A shipped template (go1, go2, a1, aliengo, b1) as a RobotSpec."""
    if name not in template_names():
        raise MetalocoError(f"unknown template '{name}'; known: {', '.join(template_names())}")
    raw = json.loads(resources.files("metaloco.robots").joinpath("templates", f"{name}.json").read_text())
    return RobotSpec(
        name=raw["name"], template=raw["name"],
        base_size=tuple(raw["base"]["size"]), base_mass=raw["base"]["mass"],
        hip_position=tuple(raw["hip"]["position"]), hip_mass=raw["hip"]["mass"], hip_radius=raw["hip"]["radius"],
        hip_width=raw["hip"]["width"], hip_offset=raw["hip"]["offset"],
        thigh_size=tuple(raw["thigh"]["size"]), thigh_mass=raw["thigh"]["mass"],
        calf_size=tuple(raw["calf"]["size"]), calf_mass=raw["calf"]["mass"],
        foot_radius=raw["foot"]["radius"], foot_mass=raw["foot"]["mass"], foot_friction=raw["foot"]["friction"],
        joint_range={k: tuple(v) for k, v in raw["joint_range"].items()},
        knee_angle=raw["knee_angle"], kp=raw["kp"], kd=raw["kd"],
        torque_limit=tuple(raw["torque_limit"]), velocity_limit=tuple(raw["velocity_limit"]),
        joint_damping=tuple(raw["joint_damping"]), joint_armature=raw["joint_armature"], sources=raw["sources"],
        layout=raw.get("layout", "back"),
    )


@functools.cache
def real_proportions() -> tuple[float, float]:
    """The largest support ratios (``RobotSpec.support_ratios``) among the templates, each a real robot measured
    from its public descriptions (``robot_facts``): stance height over half the wheelbase up to 1.78 (Go1) and
    over half the track up to 3.12 (Spot). The generator draws past them: 30 of the 40 knees-back test robots
    stand taller for their wheelbase or their track than any of these robots."""
    ratios = [load_template(name).support_ratios for name in template_names()]
    return max(r[0] for r in ratios), max(r[1] for r in ratios)


def within_real_proportions(robot: RobotSpec) -> bool:
    """Whether ``robot`` stands no taller over its wheelbase and over its track than the real robots of the
    templates (``real_proportions``)."""
    limits = real_proportions()
    return all(ratio <= limit + 1e-9 for ratio, limit in zip(robot.support_ratios, limits))


def load_robot(name_or_path: str | Path) -> RobotSpec:
    """A template by name, or a generated robot from its parameter JSON (or the MJCF beside it)."""
    text = str(name_or_path)
    if text in template_names():
        return load_template(text)
    path = Path(text)
    if path.suffix == ".xml":
        path = path.with_suffix(".json")
    if not path.exists():
        raise MetalocoError(f"no robot named '{text}': not a template ({', '.join(template_names())}) nor a file")
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise MetalocoError(f"cannot read robot file {path}: {err}") from err
    if not isinstance(data, dict):
        raise MetalocoError(f"robot file {path} does not hold robot parameters")
    return RobotSpec.from_dict(data)
