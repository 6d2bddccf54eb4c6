"""metaloco: one universal locomotion policy for many quadruped robots (MetaLoco, meta-RL + motion imitation)."""

__version__ = "0.1.0"

LEGS = ("FR", "FL", "RR", "RL")
"""Leg order used everywhere (observations, actions, arrays): the Unitree SDK order."""

JOINTS = ("hip", "thigh", "calf")
"""Canonical joints per leg: abduction about base x, thigh and calf about the leg's y axis."""


class MetalocoError(Exception):
    """Bad input (robot file, config, checkpoint, command): the message names the problem."""
