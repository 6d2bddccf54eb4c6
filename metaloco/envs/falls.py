"""The fall rule: one definition for training's termination, evaluation, ``render`` and ``play``.

A robot has fallen when, at any physics step,

- a part of it above the feet touches the floor: the base (or any body outside the four legs), or a leg
  anywhere outside its **foot region**, a sphere of the foot radius plus ``mjcf.FOOT_REGION_MARGIN`` around the
  foot centre; on **uneven ground** (a height field with any relief: the field scenes, the terrain curriculum,
  randomized bumps) only above its calf, the shin may touch; or
- its base tilts more than ``MAX_TILT_DEG`` from upright; or
- its base sinks below ``MIN_HEIGHT_FRACTION`` of its nominal stance height.

Why a foot region and not "any geom but the foot sphere": published descriptions give the calf collision
capsules that end about a centimetre above the foot sphere, and soft foot contacts (``solimp`` widths of a
few centimetres) let those touch the floor in an ordinary stance. A margin of 3 cm covers that penetration
and those calf ends, and stays far below the knee (calves are 0.1 m and longer). Generated robots' calf
boxes end 2.5 foot radii above the foot centre, so their box corners lie outside the region: their
falls are what they were. Tilt and height catch robots whose upper parts have no collision shapes (a
description that collides only through meshes, imported without them) and so could lie on the floor
untouched.

Why a shin may touch uneven ground: a blind robot finds a step with its feet and shins, a shin that meets a step's
edge is what climbing stairs looks like, and ending the episode there stopped every terrain run at 0.2 h0
stairs: on the shipped default's field test 37 of the 39 falls on 0.2 h0 stairs down and 14 of the 36 on 0.3 h0
stairs up were a front leg touching above its foot (a shin on an edge, where looked at), most others the trunk.
Blind terrain policies of the legged_gym lineage end an episode on a trunk contact only, and the field's
measurements of public descriptions (SPEC 16) count a fall when a body above the calf touches. On a plane a shin
on the floor is a leg folding under the robot, and SPEC 7's rule (any contact above the feet) stays, so every
flat-ground protocol measures what it did.

The MJCF contract (``metaloco.robots.mjcf``) gives the sensors: per leg, floor contacts inside the foot
region, of the calf's subtree and of the whole leg's; and floor contacts of the whole robot. The functions
here work on numpy arrays and torch tensors alike.
"""

from __future__ import annotations

import math

from metaloco import LEGS
from metaloco.robots.mjcf import SENSOR_LAYOUT

MAX_TILT_DEG = 60.0
MIN_HEIGHT_FRACTION = 0.4
MIN_UP_Z = math.cos(math.radians(MAX_TILT_DEG))

CAUSES = ("base", *(f"{leg} leg" for leg in LEGS), "tilt", "height")
"""Fall causes by code - 1 (code 0: no fall). A contact names the part that touched ("FR leg": above its foot)."""

_REGION = slice(*SENSOR_LAYOUT["foot_contact"])
_LEG = slice(*SENSOR_LAYOUT["leg_contact"])
_CALF = slice(*SENSOR_LAYOUT["calf_contact"])
_ROBOT = SENSOR_LAYOUT["robot_contact"][0]


def contacts_above_feet(sensordata, uneven=False):
    """``(base, legs)``: the base (or a body outside the legs) touches the floor (...,); each leg touches it
    outside its foot region (..., 4), or only above its calf where the ground is ``uneven`` (a bool, or a mask
    broadcasting against ``sensordata[..., 0]``). ``sensordata`` (..., nsensordata) of one or more physics steps."""
    region, calf, leg = sensordata[..., _REGION], sensordata[..., _CALF], sensordata[..., _LEG]
    base = sensordata[..., _ROBOT] - leg.sum(-1) > 0.5
    above_calf = leg - calf > 0.5
    shin = calf - region > 0.5
    if isinstance(uneven, bool):
        return base, above_calf if uneven else above_calf | shin
    return base, above_calf | (shin & ~uneven[..., None])


def up_z(quat):
    """World z component of the base's z axis (1 upright, 0 on its side) from quaternions (..., 4) (w, x, y, z)."""
    x, y = quat[..., 1], quat[..., 2]
    return 1 - 2 * (x * x + y * y)


def fall_code(base_touch, legs_touch, quat, height, nominal_height):
    """Integer code per robot: 0 standing, else 1 + the index of the first cause in ``CAUSES`` that holds.

    ``base_touch`` (...,) and ``legs_touch`` (..., 4) from ``contacts_above_feet`` (reduced over physics
    steps by the caller), ``quat`` (..., 4) and ``height`` (...,) of the base, ``nominal_height`` (...,)."""
    tilted = up_z(quat) < MIN_UP_Z
    low = height < MIN_HEIGHT_FRACTION * nominal_height
    code = _where(low, len(CAUSES), 0 * height)
    code = _where(tilted, len(CAUSES) - 1, code)
    for leg in reversed(range(len(LEGS))):
        code = _where(legs_touch[..., leg], 2 + leg, code)
    code = _where(base_touch, 1, code)
    return code.long() if hasattr(code, "long") else code.astype(int)


def cause_name(code: int) -> str | None:
    return None if code == 0 else CAUSES[code - 1]


def _where(mask, value, other):
    """``value`` where ``mask`` holds, else ``other`` (numpy or torch)."""
    return mask * value + ~mask * other
