"""The test robot set (SPEC 10): unseen robots, with their disjointness from the training set checked, not assumed."""

from __future__ import annotations

from dataclasses import dataclass

from metaloco import MetalocoError
from metaloco.robots.generator import generate_robots
from metaloco.robots.spec import RobotSpec

TEST_SEED = 1000
"""Seed of the default test set; training uses TRAIN_ROBOT_SEED (1), and any overlap is refused."""
TEST_TEMPLATES = ("go1", "aliengo")
TEST_COUNT = 40


@dataclass(frozen=True)
class TestSet:
    templates: tuple[str, ...]
    layouts: tuple[str, ...] | None  # leg layouts drawn for knees-back templates' robots (None: the template's)
    seed: int


TEST_SETS = {
    # the paper's: 40 knees-back robots from Go1 and Aliengo
    "default": TestSet(TEST_TEMPLATES, None, TEST_SEED),
    # the other layouts: Go1 and Aliengo robots with knees forward, facing or apart, and ANYmal-C robots (facing)
    "layouts": TestSet(("go1", "aliengo", "anymal_c"), ("forward", "facing", "apart"), 2000),
    # every layout mixed, for the protocols
    "mixed": TestSet(("go1", "aliengo", "anymal_c"), ("back", "forward", "facing", "apart"), 3000),
}
"""Named generated test sets (``eval --test-set``), by seed disjoint from each other and from training."""

# Identity fields: two robots with the same physical parameters are the same robot whatever their names.
_IDENTITY_FIELDS = ("name", "seed", "index", "scales", "sources", "derived")


def robot_key(robot: RobotSpec | dict) -> tuple:
    """The physical parameters of a robot, rounded so a JSON round trip compares equal."""
    data = robot.to_dict() if isinstance(robot, RobotSpec) else {"layout": "back", **robot}  # saved before layouts
    return tuple(sorted((k, _rounded(v)) for k, v in data.items() if k not in _IDENTITY_FIELDS))


def _rounded(value):
    if isinstance(value, float):
        return round(value, 9)
    if isinstance(value, (list, tuple)):
        return tuple(_rounded(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((k, _rounded(v)) for k, v in value.items()))
    return value


def seen_in_training(robots: list[RobotSpec], training: list[dict]) -> list[str]:
    """Names of ``robots`` whose parameters equal a training robot's (``training``: checkpoint robot dicts)."""
    keys = {robot_key(t) for t in training}
    return [r.name for r in robots if robot_key(r) in keys]


def unseen_robot_set(training: list[dict], count: int = TEST_COUNT, templates: tuple[str, ...] = TEST_TEMPLATES,
                     seed: int = TEST_SEED, layouts: tuple[str, ...] | None = None) -> list[RobotSpec]:
    """``count`` generated robots disjoint from ``training`` by seed and by parameters, or a MetalocoError."""
    train_seeds = {t.get("seed") for t in training if t.get("seed") is not None}
    if seed in train_seeds:
        raise MetalocoError(f"test seed {seed} was used to generate the training robots; choose another --test-seed")
    robots = generate_robots(list(templates), count, seed, layouts)
    overlap = seen_in_training(robots, training)
    if overlap:
        raise MetalocoError(f"{len(overlap)} test robots equal training robots ({', '.join(overlap[:3])}); "
                            "the test set must be unseen")
    return robots
