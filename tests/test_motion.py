"""Gait planner, leg kinematics and the reference motion generator."""

import dataclasses
import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from metaloco.motion.gait import GAITS, get_gait
from metaloco.motion.reference import (
    Command,
    ReferenceGenerator,
    base_pose,
    feet_in_base,
    gravity_offsets,
    reference_joint_angles,
)
from metaloco.robots.batch import RobotTensors
from metaloco.robots.generator import generate_robots
from metaloco.robots.kinematics import leg_fk, leg_ik
from metaloco.robots.spec import load_template


def test_trot_duty_factor_and_diagonal_pairs():
    gait = get_gait("trot")
    t = np.arange(0, 5.0, 0.001)
    contact = gait.contact(t)
    assert contact.mean(0) == pytest.approx([0.5] * 4, abs=2e-3)
    assert (contact[:, 0] == contact[:, 3]).all() and (contact[:, 1] == contact[:, 2]).all()  # FR+RL, FL+RR
    assert (contact[:, 0] != contact[:, 1]).mean() > 0.99
    phase = gait.phase(t)
    assert phase.min() >= -math.pi and phase.max() < math.pi


@pytest.mark.parametrize("name", list(GAITS))
def test_every_gait_has_its_duty_factor(name):
    gait = GAITS[name]
    contact = gait.contact(np.arange(0, 10 * gait.period, 0.0005))
    assert contact.mean() == pytest.approx(gait.duty, abs=2e-3)


def test_phase_advances_linearly_in_stance_and_swing():
    gait = get_gait("walk")  # duty 0.75: stance phase speed pi / (0.75 T), swing pi / (0.25 T)
    t = np.array([0.0, 1e-3])
    d = np.diff(gait.phase(t + 0.3 * gait.period), axis=0)[0]
    speeds = sorted(set(np.round(d / 1e-3, 3)))
    assert speeds[0] == pytest.approx(math.pi / (0.75 * gait.period), rel=1e-3)
    assert speeds[-1] == pytest.approx(math.pi / (0.25 * gait.period), rel=1e-3)


def test_gait_same_on_numpy_and_torch():
    gait = get_gait("trot")
    t = np.linspace(0, 2, 101)
    assert np.allclose(gait.phase(t), gait.phase(torch.tensor(t)).numpy())


def test_fk_of_ik_returns_the_feet():
    gen = torch.Generator().manual_seed(0)
    d = torch.float64
    q = torch.stack([torch.empty(500, dtype=d).uniform_(-0.5, 0.5, generator=gen),
                     torch.empty(500, dtype=d).uniform_(-0.5, 1.5, generator=gen),
                     torch.empty(500, dtype=d).uniform_(-2.5, -0.5, generator=gen)], -1)
    offset = torch.full((500,), -0.08, dtype=d)
    l1, l2 = torch.full((500,), 0.213, dtype=d), torch.full((500,), 0.25, dtype=d)
    feet = leg_fk(q, offset, l1, l2)
    assert torch.allclose(leg_fk(leg_ik(feet, offset, l1, l2), offset, l1, l2), feet, atol=1e-9)
    # Joint angles come back wherever the foot is below the thigh joint (the IK's branch).
    below = (-l1 * torch.cos(q[:, 1]) - l2 * torch.cos(q[:, 1] + q[:, 2])) < 0
    assert below.float().mean() > 0.9
    assert torch.allclose(leg_ik(feet, offset, l1, l2)[below], q[below], atol=1e-7)


def test_fk_of_ik_on_the_knees_forward_branch_and_the_mirrored_stance():
    gen = torch.Generator().manual_seed(1)
    d = torch.float64
    q = torch.stack([torch.empty(500, dtype=d).uniform_(-0.5, 0.5, generator=gen),
                     torch.empty(500, dtype=d).uniform_(-1.5, 0.5, generator=gen),
                     torch.empty(500, dtype=d).uniform_(0.5, 2.5, generator=gen)], -1)  # knees forward: calf > 0
    offset = torch.full((500,), 0.08, dtype=d)
    l1, l2 = torch.full((500,), 0.25, dtype=d), torch.full((500,), 0.3, dtype=d)
    feet = leg_fk(q, offset, l1, l2)
    forward = leg_ik(feet, offset, l1, l2, knee=1.0)
    assert torch.allclose(leg_fk(forward, offset, l1, l2), feet, atol=1e-9)
    assert (forward[:, 2] >= 0).all()
    below = (-l1 * torch.cos(q[:, 1]) - l2 * torch.cos(q[:, 1] + q[:, 2])) < 0
    assert torch.allclose(forward[below], q[below], atol=1e-7)
    # A foot under the thigh joint: the knees-forward leg is the knees-back one mirrored front to back.
    under = torch.tensor([[0.0, 0.08, -0.4]], dtype=d)
    back = leg_ik(under, offset[:1], l1[:1], l2[:1])
    front = leg_ik(under, offset[:1], l1[:1], l2[:1], knee=torch.ones(1, dtype=d))
    assert torch.allclose(front, back * torch.tensor([1.0, -1.0, -1.0], dtype=d), atol=1e-12)


def test_fk_conventions():
    zero = torch.zeros(1, 3)
    one = torch.ones(1)
    assert torch.allclose(leg_fk(zero, 0.1 * one, one, one), torch.tensor([[0.0, 0.1, -2.0]]))
    back = leg_fk(torch.tensor([[0.0, 0.3, 0.0]]), 0 * one, one, one)
    assert back[0, 0] < 0  # positive thigh angle swings the foot backward
    bent = leg_fk(torch.tensor([[0.0, 0.0, -0.5]]), 0 * one, one, one)
    assert bent[0, 0] > 0  # negative calf: knee behind, foot ahead of the knee


def _reference(robots, v, w, n_steps, dt=0.02):
    params = RobotTensors.from_specs(robots)
    b = len(robots)
    cmd = Command.at_origin(torch.full((b,), v), torch.full((b,), w))
    gen = ReferenceGenerator()
    return params, cmd, [gen(params, cmd, torch.full((b,), k * dt)) for k in range(n_steps)]


def test_base_covers_v_t_and_turns_w_t():
    _, cmd, refs = _reference([load_template("go1")], 0.5, 0.0, 101)
    assert refs[-1].base_pos[0, 0] == pytest.approx(1.0, abs=1e-5)
    _, cmd, refs = _reference([load_template("go1")], 0.4, 0.6, 101)
    assert refs[-1].base_yaw[0] == pytest.approx(1.2, abs=1e-5)
    radius = 0.4 / 0.6
    xy = refs[-1].base_pos[0, :2]
    assert torch.allclose(xy, torch.tensor([radius * math.sin(1.2), radius * (1 - math.cos(1.2))]), atol=1e-5)
    xy_small, _ = base_pose(Command.at_origin(torch.tensor([0.4]), torch.tensor([1e-9])), torch.tensor([2.0]))
    assert torch.allclose(xy_small, torch.tensor([[0.8, 0.0]]), atol=1e-6)


def test_stance_feet_stay_fixed_and_swing_lifts():
    robots = generate_robots(["go1", "aliengo"], 4, 1)
    _, _, refs = _reference(robots, 0.6, 0.3, 120, dt=0.005)
    for k in range(1, len(refs)):
        both = (refs[k].contact > 0) & (refs[k - 1].contact > 0)
        moved = (refs[k].feet_pos - refs[k - 1].feet_pos).norm(dim=-1)
        assert (moved[both] < 1e-5).all()
        swing = refs[k].contact == 0
        assert (refs[k].feet_pos[..., 2][swing] >= torch.tensor([r.foot_radius for r in robots])[:, None]
                .expand(-1, 4)[swing] - 1e-6).all()
    apex = max(float(r.feet_pos[0, :, 2].max()) for r in refs) - robots[0].foot_radius
    assert apex == pytest.approx(robots[0].swing_height, rel=0.02)


def test_at_mid_stance_a_foot_is_under_its_thigh_joint():
    robot = load_template("go1")
    params, cmd, _ = _reference([robot], 0.5, 0.4, 1)
    gen = ReferenceGenerator()
    # FR stance is [0.25, 0.5) of the cycle: mid-stance at t = 0.375 s.
    ref = gen(params, cmd, torch.tensor([0.375]))
    feet = feet_in_base(ref)
    expected = torch.tensor(robot.foot_stance_positions())
    assert torch.allclose(feet[0, 0, :2], expected[0, :2], atol=1e-6)
    assert torch.allclose(reference_joint_angles(params, ref)[0, :3],
                          torch.tensor(robot.stance_pose[:3]), atol=1e-4)


def test_reference_cli_writes_arrays_and_plot(tmp_path):
    out, plot = tmp_path / "ref.npz", tmp_path / "ref.png"
    subprocess.run([sys.executable, "-m", "metaloco.cli", "reference", "--robot", "go1", "--vx", "0.5", "--wz", "0.2",
                    "--duration", "2", "--out", str(out), "--plot", str(plot)], check=True, capture_output=True)
    data = np.load(out)
    assert data["t"].shape == (100,) and data["feet_pos"].shape == (100, 4, 3)
    assert data["joint_pos"].shape == (100, 12) and data["contact"].shape == (100, 4)
    assert plot.stat().st_size > 10_000


def test_gravity_offsets_are_the_joint_torques_of_the_stance_feet_carrying_the_weight_over_kp():
    """A leg with equal links bent symmetrically (thigh theta, calf -2 theta) has its foot under the thigh joint: the
    weight's share m g / n loads the calf by (m g / n) l sin(theta), the thigh not at all, the abduction by its lateral
    offset d; divided by kp, the knee's target lies that far toward extension."""
    robots = RobotTensors.from_specs([load_template("go1")])
    link, theta, mass, kp = 0.2, 0.6, 12.0, 30.0
    robots = dataclasses.replace(robots, thigh_length=torch.tensor([link]), calf_length=torch.tensor([link]),
                                 mass=torch.tensor([mass]), kp=torch.tensor([kp]))
    q = torch.tensor([0.0, theta, -2 * theta] * 4)[None]
    d = robots.hip_offset[0]  # signed: left +, right -
    for contact, n in (([1.0, 1.0, 1.0, 1.0], 4), ([1.0, 0.0, 0.0, 1.0], 2)):
        offsets = gravity_offsets(robots, SimpleNamespace(contact=torch.tensor([contact])), q).reshape(4, 3)
        share = mass * 9.81 / n
        for leg, on in enumerate(contact):
            expected = torch.tensor([-share * float(d[leg]), 0.0, share * link * math.sin(theta)]) * on / kp
            assert torch.allclose(offsets[leg], expected, atol=1e-6), (contact, leg)
    flight = gravity_offsets(robots, SimpleNamespace(contact=torch.zeros(1, 4)), q)
    assert torch.equal(flight, torch.zeros(1, 12))  # nothing carries a robot in the air
