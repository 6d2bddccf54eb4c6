"""Shared fixtures: small robot sets, a fixed torch thread count."""

import os

import pytest
import torch

os.environ.setdefault("MUJOCO_GL", "egl")
torch.set_num_threads(1)


@pytest.fixture(scope="session")
def hundred_robots():
    from metaloco.robots.generator import generate_robots

    return generate_robots(["go1", "aliengo", "go2", "a1", "b1"], 100, 7)


@pytest.fixture(scope="session")
def train_robots():
    from metaloco.robots.generator import generate_robots

    return generate_robots(["go1", "aliengo"], 4, 1)
