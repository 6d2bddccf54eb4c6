"""Procedural morphology generation (paper, "Morphology Generation"; SPEC 4).

For each link type (base, thigh, calf) four factors ``[s_x, s_y, s_z, s_m] ~ U[0.5, 1.5]`` are drawn and
applied to that type's nominal size and mass, for all four legs alike. The hip joints move with the base's
``s_x, s_y``; a thigh's or calf's length is its ``l_z``. Hip links and feet keep their nominal parameters.

Gains rule. Torque limits, joint damping and armature are the template's values times
``w = (m_total * l_leg) / (m_total_template * l_leg_template)``: the gravity torque a leg holds in stance
grows with weight times leg length. PD gains (kp, kd) take ``w`` times two corrections, each applied when
above 1, and never fall below the template's own gains:

- slenderness ``(l_leg / hip_x) / (l_leg_template / hip_x_template)``: with every knee pointing backward, a
  robot whose legs are long for the spacing of its hips sways backward onto its rear knees under PD alone
  unless its joints are stiffer. Measured on 100 generated robots holding the stance for 2 s: with ``w``
  alone 15 fell onto a knee or tilted past 0.35 rad; with the slenderness ratio, none (tests/test_robots.py).
- knee lever squared, ``((l_calf / l_calf_template) / (l_leg / l_leg_template))^2``: the knee holds the
  weight over the calf's lever arm, so a robot whose calf grew more than its leg needs a stiffer knee than
  ``w`` gives; a long calf on a short thigh also bends the knee further for the same stride.
- floor ``kp >= kp_template``: ``w`` makes light or short-legged robots softer than their template, and they
  sag onto a rear calf walking backward (a 12 M-sample GRU policy fell on such robots at -0.3 and -0.4 m/s).

The last two were measured with that policy unchanged, replayed on generated sets it was not tested on
(seeds 2000, 3000, 4000; 480 episodes each at -0.4, -0.3 and +0.4 m/s): survival 0.950 / 0.969 / 0.944 with
the lever once and no floor, 1.000 / 1.000 / 0.985 with the squared lever and the floor. Retrained on robots
with this rule, the GRU policy survived every walk and mass-curriculum episode on the 40 test robots
(docs/results.md).
"""

from __future__ import annotations

import dataclasses
import zlib

import numpy as np

from metaloco import MetalocoError
from metaloco.robots.spec import KNEE_LAYOUTS, RobotSpec, load_template

SCALE_LOW, SCALE_HIGH = 0.5, 1.5
LINK_TYPES = ("base", "thigh", "calf")


def robot_name(template: str, seed: int, index: int) -> str:
    return f"{template}_s{seed}_{index:03d}"


def generate_robot(template: RobotSpec | str, seed: int, index: int, layouts: tuple[str, ...] | None = None,
                   knee_spread: float = 0.0) -> RobotSpec:
    """One procedural robot, reproducible from (template, seed, index); its leg layout is the template's, or, for a
    knees-back template, one of ``layouts`` drawn from its own stream (so the shapes are the same with and without
    a layout draw). A template of another layout keeps it: ANYmal's heavy legs all bent one way do not hold the
    stance under its gains (ANYmal-C robots holding the home pose for 2 s, seed 77: of 12 generated with every knee
    back or forward, 10 fell onto a calf; of the 8 facing or apart and the template, none).

    ``knee_spread`` (rad): the nominal knee angle, and with it the stance and its height, is drawn uniformly within
    that of the template's, from a stream of its own (0: the template's, the shapes as without it). Imported robots
    stand at the product's -1.5 rad and generated ANYmal-C ones at the template's -1.12; a policy that met one
    stance per template put an imported ANYmal-style model 4 cm off its own height (base-height kernel 0.55)."""
    tpl = load_template(template) if isinstance(template, str) else template
    rng = np.random.default_rng([seed, index, zlib.crc32(tpl.template.encode())])
    layout = tpl.layout
    if layouts and tpl.layout == "back":
        unknown = [name for name in layouts if name not in KNEE_LAYOUTS]
        if unknown:
            raise MetalocoError(f"unknown leg layouts {', '.join(unknown)}; known: {', '.join(KNEE_LAYOUTS)}")
        draw = np.random.default_rng([seed, index, zlib.crc32(b"layout")])
        layout = layouts[int(draw.integers(len(layouts)))]
    knee = tpl.knee_angle
    if knee_spread > 0:
        draw = np.random.default_rng([seed, index, zlib.crc32(b"stance")])
        lo, hi = tpl.joint_range["calf"]
        knee = min(max(knee + float(draw.uniform(-knee_spread, knee_spread)), lo + 0.05), hi - 0.05)
    scales = {link: tuple(float(v) for v in rng.uniform(SCALE_LOW, SCALE_HIGH, size=4)) for link in LINK_TYPES}
    bx, by, bz, bm = scales["base"]
    tx, ty, tz, tm = scales["thigh"]
    cx, cy, cz, cm = scales["calf"]
    shaped = dataclasses.replace(
        tpl,
        name=robot_name(tpl.template, seed, index),
        base_size=(tpl.base_size[0] * bx, tpl.base_size[1] * by, tpl.base_size[2] * bz),
        base_mass=tpl.base_mass * bm,
        hip_position=(tpl.hip_position[0] * bx, tpl.hip_position[1] * by),
        thigh_size=(tpl.thigh_size[0] * tx, tpl.thigh_size[1] * ty, tpl.thigh_size[2] * tz),
        thigh_mass=tpl.thigh_mass * tm,
        calf_size=(tpl.calf_size[0] * cx, tpl.calf_size[1] * cy, tpl.calf_size[2] * cz),
        calf_mass=tpl.calf_mass * cm,
        seed=seed,
        index=index,
        scales=scales,
        layout=layout,
        knee_angle=knee,
    )
    return scale_gains(shaped, tpl)


def scale_gains(robot: RobotSpec, template: RobotSpec) -> RobotSpec:
    """Apply the gains rule (module docstring) to ``robot`` relative to ``template``."""
    factor = (robot.total_mass * robot.leg_length) / (template.total_mass * template.leg_length)
    leg_ratio = robot.leg_length / template.leg_length
    slenderness = max(1.0, leg_ratio * template.hip_position[0] / robot.hip_position[0])
    knee_lever = max(1.0, (robot.calf_length / template.calf_length) / leg_ratio)
    stiffness = max(1.0, factor * slenderness * knee_lever**2)
    return dataclasses.replace(
        robot,
        kp=template.kp * stiffness,
        kd=template.kd * stiffness,
        torque_limit=tuple(t * factor for t in template.torque_limit),
        joint_damping=tuple(d * factor for d in template.joint_damping),
        joint_armature=template.joint_armature * factor,
    )


def generate_robots(templates: list[str], count: int, seed: int, layouts: tuple[str, ...] | None = None,
                    knee_spread: float = 0.0) -> list[RobotSpec]:
    """``count`` robots; robot ``i`` comes from ``templates[i % len(templates)]`` (templates used in turn), each with
    its template's leg layout or one drawn from ``layouts``, and its knee angle within ``knee_spread`` of the
    template's (``generate_robot``)."""
    if count <= 0:
        raise MetalocoError(f"robot count must be positive, got {count}")
    if not templates:
        raise MetalocoError("at least one template is needed")
    specs = [load_template(t) for t in templates]
    return [generate_robot(specs[i % len(specs)], seed, i, layouts, knee_spread) for i in range(count)]
