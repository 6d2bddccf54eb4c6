"""What a picture of a model shows: the geom groups to draw, for ``render`` and ``play --video`` alike.

MuJoCo draws geom groups 0-2 by default. Public descriptions put their visual meshes there and their collision
shapes in group 3; imported without the meshes (``--primitives-only``, or shipped without them), such a robot
has nothing left in groups 0-2 and a video shows an empty floor. Then its collision shapes are drawn instead.
"""

from __future__ import annotations

import mujoco
import numpy as np


def scene_option(model: mujoco.MjModel) -> mujoco.MjvOption:
    """MuJoCo's default drawing options, with every group holding a robot geom switched on when none of the
    robot's geoms (those not on the world body) is visible in the default groups."""
    option = mujoco.MjvOption()
    robot = model.geom_bodyid > 0
    alpha = model.geom_rgba[:, 3].copy()
    textured = model.geom_matid >= 0  # a material's colour is the one drawn
    alpha[textured] = model.mat_rgba[model.geom_matid[textured], 3]
    shown = robot & (alpha > 0)
    default_groups = np.flatnonzero(option.geomgroup)
    if not (shown & np.isin(model.geom_group, default_groups)).any():
        for group in np.unique(model.geom_group[shown]):
            if 0 <= group < len(option.geomgroup):
                option.geomgroup[group] = 1
    return option
