"""Shared fixtures: small robot sets, a fixed torch thread count."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
# Idle OpenMP workers yield instead of spinning, so tests beside another torch process do not starve it.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import pytest  # noqa: E402
import torch  # noqa: E402

torch.set_num_threads(1)


@pytest.fixture(scope="session")
def hundred_robots():
    from metaloco.robots.generator import generate_robots

    return generate_robots(["go1", "aliengo", "go2", "a1", "b1"], 100, 7)


@pytest.fixture(scope="session")
def train_robots():
    from metaloco.robots.generator import generate_robots

    return generate_robots(["go1", "aliengo"], 4, 1)
