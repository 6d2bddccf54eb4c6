"""Reference motion generator (SPEC 6), batched in torch. A training tool: deployment never runs it.

Given a constant command (forward and lateral speed ``vx, vy`` in the base heading frame, turning rate ``wz``
and a gait, each row its own), and a robot's stance parameters it gives, at any time ``tau`` since the start of
an episode, the base pose and velocity (the command integrated, at the nominal height) and the four feet (world
frame). A foot touching down lands where its thigh joint will be at the
middle of its stance, projected to the ground (a Raibert-style rule), and stays there through the stance;
in swing it moves linearly in the horizontal plane from lift-off to touch-down and rises with the smooth
bump ``h (1 - cos 2 pi s) / 2`` whose apex ``h`` is proportional to leg length. Everything is closed form in
``tau``, so the reference needs no state and any time can be queried (reference state initialization).

On ground that is not flat (a ``ground`` height query given): footholds lie on the ground surface, a swing's
bump rides on a clearance line that climbs from its lift-off ground to the highest ground along its path in the
first third of the swing and comes down to its touch-down ground in the last (``clearance_line``), and the base
keeps its nominal height above ``support``, the mean ground height of the four feet (a swing foot's taken on
the straight line from its lift-off ground to its touch-down ground), so it climbs a step as the feet do rather
than when its centre passes the edge. Without a query the ground is z = 0 and the reference is exactly the flat
one. A swing that only rose linearly from its lift-off ground to its touch-down ground under its bump (apex
0.24 leg lengths: 8 cm on a Go1) passed through the riser of any step higher than about its apex, unless the
edge lay mid-swing: through the 10 and 13 cm stairs of the field test's targets for a Go1.

A gait whose legs all swing at once (``Gait.flight``: the pronk) flies: through the swing the base follows the
ballistic arc that lands it at its nominal height, taking off at ``g T_f / 2`` upward (``T_f`` the flight time;
apex ``g T_f^2 / 8`` above the nominal height), and through the stance it dips by the half sine ``-A sin(pi u)``
(``u`` the stance fraction) whose ends match the landing and take-off speeds, ``A = g T_f T_s / (2 pi)``. A
base held at its height through a flight would ask the legs for what no body can do: stay up with no foot down.
Every other gait keeps a foot on the ground and its base at the nominal height.

A gait with a ``Gait.sway`` (the walk) moves its base sideways, away from the side whose feet are in the air, by
the first harmonic of the legs' swing (``Gait.sway_weights``) times the stance's half width: the walk's base peaks
at 0.3 half widths (about 4 cm on a Go1) to the left while the right legs swing, one after the other, so it stays
over the triangle of the three feet down. With the base held on the centre line, the walk put the centre of mass
on the edge of that triangle, and the joystick policies fell over by tilting in 25 of 30 falls at 0.2 m/s. The
pace sways 0.2 half widths: on a line of two feet nothing is statically stable, and a linear inverted pendulum
(``y'' = g / h (y - y_feet)``) of a Go1's height, h = 0.3 m, alternating supports every 0.25 s has its periodic
orbit at ``y - y_feet = W cosh(w (t - t_mid)) / cosh(w T / 4)``, ``w = sqrt(g / h)``: 0.21 W toward the stance feet
at mid-stance, back on the centre line at each change (the walk's and pace's switch points; the sway's first
harmonic is what the reference follows). On the centre line the pace fell by tilting in 39 of its 39 falls.

The stand gait (duty 1) keeps every foot in stance under its thigh joint; with its zero command the base holds
still. When and how a gait changes inside an episode (at an instant when every foot is on the ground, the clock
continuous) is the environment's rule (``LocomotionEnv.change_commands``); the reference only sees the command
in force since its anchor.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields

import torch

from metaloco.motion.gait import GAIT_NAMES, GAITS, Gait, get_gait
from metaloco.robots.batch import RobotTensors
from metaloco.robots.kinematics import leg_fk, leg_ik


@dataclass
class Reference:
    base_pos: torch.Tensor  # (B, 3) world
    base_yaw: torch.Tensor  # (B,)
    base_vel: torch.Tensor  # (B, 3) world
    yaw_rate: torch.Tensor  # (B,)
    heading_vel: torch.Tensor  # (B, 3) the base velocity in its heading frame: forward, left, up
    feet_pos: torch.Tensor  # (B, 4, 3) world
    contact: torch.Tensor  # (B, 4) 1 in stance
    phase: torch.Tensor  # (B, 4) in [-pi, pi)
    support: torch.Tensor  # (B,) the ground height the base's nominal height is measured from (0 on flat ground)

    def split(self, sizes: tuple[int, ...]) -> list[Reference]:
        """Consecutive row blocks of ``sizes`` rows (one evaluation serving several callers)."""
        parts = [getattr(self, f.name).split(list(sizes)) for f in fields(self)]
        return [Reference(*block) for block in zip(*parts)]


@dataclass
class Command:
    """A command per environment, constant from its anchor (the episode start, or the step it last changed at:
    ``LocomotionEnv.change_commands``), with the reference base pose and the gait clock at that anchor; ``tau``
    counts from the anchor."""

    vx: torch.Tensor  # (B,) forward speed, m/s, base heading frame
    vy: torch.Tensor  # (B,) lateral speed (to the left), m/s
    wz: torch.Tensor  # (B,) turning rate, rad/s
    gait: torch.Tensor  # (B,) long: index into GAIT_NAMES
    start_xy: torch.Tensor  # (B, 2)
    start_yaw: torch.Tensor  # (B,)
    gait_time0: torch.Tensor  # (B,) gait clock at tau = 0, s (the clock reads gait_time0 / period in cycles)

    @staticmethod
    def zeros(n: int, device: torch.device | str = "cpu") -> Command:
        """``n`` rows of a zero trot command at the origin."""
        z = torch.zeros(n, device=device)
        return Command(z, z.clone(), z.clone(), torch.zeros(n, dtype=torch.long, device=device),
                       torch.zeros(n, 2, device=device), z.clone(), z.clone())

    @staticmethod
    def at_origin(vx: torch.Tensor, wz: torch.Tensor, vy: torch.Tensor | None = None, gait: str = "trot",
                  gait_time0: torch.Tensor | None = None) -> Command:
        """Rows of ``(vx, vy, wz)`` at ``gait`` from the origin, heading 0 (clock 0 unless given)."""
        zero = torch.zeros_like(vx)
        return Command(vx, zero.clone() if vy is None else vy, wz,
                       torch.full(vx.shape, gait_index(gait), dtype=torch.long, device=vx.device),
                       torch.zeros(*vx.shape, 2, device=vx.device), zero.clone(),
                       zero.clone() if gait_time0 is None else gait_time0)

    def take(self, ids: torch.Tensor) -> Command:
        """The rows ``ids``."""
        return Command(*(getattr(self, f.name)[ids] for f in fields(self)))

    def put(self, ids: torch.Tensor, rows: Command) -> None:
        """Overwrite rows ``ids`` with ``rows``, in place."""
        for f in fields(self):
            getattr(self, f.name)[ids] = getattr(rows, f.name)

    def cat(self, other: Command) -> Command:
        """These rows followed by ``other``'s."""
        return Command(*(torch.cat((getattr(self, f.name), getattr(other, f.name))) for f in fields(self)))

    def repeat(self, times: int) -> Command:
        """The rows ``times`` over, one block after another."""
        return Command(*(torch.cat([getattr(self, f.name)] * times) for f in fields(self)))


@dataclass
class GaitTable:
    """The planner's gaits as tensors, row ``i`` gait ``GAIT_NAMES[i]``: what a batch of per-row gaits indexes."""

    period: torch.Tensor  # (G,)
    duty: torch.Tensor  # (G,)
    offsets: torch.Tensor  # (G, 4)
    flight: torch.Tensor  # (G,) bool: Gait.flight
    sway_weights: torch.Tensor  # (G, 4): Gait.sway_weights

    @staticmethod
    def build(device: torch.device | str = "cpu") -> GaitTable:
        gaits = [GAITS[name] for name in GAIT_NAMES]
        return GaitTable(torch.tensor([g.period for g in gaits], device=device),
                         torch.tensor([g.duty for g in gaits], device=device),
                         torch.tensor([g.offsets for g in gaits], device=device),
                         torch.tensor([g.flight for g in gaits], device=device),
                         torch.tensor([g.sway_weights for g in gaits], device=device))


def gait_index(name: str) -> int:
    """A gait's command index (``GAIT_NAMES``)."""
    return GAIT_NAMES.index(get_gait(name).name)


REACH_FRACTION = 0.9
"""A stance foot may be as far from its thigh joint as this fraction of the leg's full length."""


def reachable_speed(params: RobotTensors, gait: Gait) -> torch.Tensor:
    """The fastest speed (B,) each robot's legs can follow at ``gait``: the stride against leg reach.

    In stance the foot stays put while the base covers ``|v| * duty * period``; the foot, under the thigh joint
    at mid-stance, is then half that stride ahead of it and behind it. With the thigh joint at its nominal
    height ``h`` above the foot centre and the foot allowed ``REACH_FRACTION`` of the leg length ``l`` from it,
    the half stride is at most ``sqrt((REACH_FRACTION l)^2 - h^2)``, in any horizontal direction (the rule
    limits ``|(vx, vy)|``). A still gait (duty 1) has no limit."""
    leg = REACH_FRACTION * (params.thigh_length + params.calf_length)
    height = params.nominal_height - params.foot_radius
    half_stride = (leg.square() - height.square()).clamp(min=0).sqrt()
    stance = gait.duty * gait.period
    if gait.duty >= 1.0:
        return torch.full_like(leg, math.inf)
    return 2 * half_stride / stance


def reachable_speeds(params: RobotTensors) -> torch.Tensor:
    """``reachable_speed`` of every robot (B,) at every gait: (B, G), columns in ``GAIT_NAMES`` order."""
    return torch.stack([reachable_speed(params, GAITS[name]) for name in GAIT_NAMES], dim=-1)


def limit_to_reach(vx: torch.Tensor, vy: torch.Tensor, reach: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``(vx, vy)`` shortened, direction kept, to at most ``reach`` (elementwise). A purely forward command is
    clipped to ``±reach`` exactly."""
    speed = torch.hypot(vx, vy).clamp(min=1e-12)
    reach = torch.where(torch.isinf(reach), speed, reach)  # a still gait has no limit
    cap_x, cap_y = reach * (vx.abs() / speed), reach * (vy.abs() / speed)
    return torch.maximum(torch.minimum(vx, cap_x), -cap_x), torch.maximum(torch.minimum(vy, cap_y), -cap_y)


def base_pose(cmd: Command, tau: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Base position (B.., 2) and heading (B..) at ``tau`` (B..), broadcast against ``cmd``'s (B,) fields."""
    extra = (1,) * (tau.dim() - 1)  # per-leg (and per-footfall) times carry trailing dimensions
    vx, vy, w = cmd.vx.view(-1, *extra), cmd.vy.view(-1, *extra), cmd.wz.view(-1, *extra)
    yaw0, xy0 = cmd.start_yaw.view(-1, *extra), cmd.start_xy.view(-1, *extra, 2)
    yaw = yaw0 + w * tau
    half = 0.5 * w * tau
    # Exact integral of R(yaw0 + w s) (vx, vy) over [0, tau]: tau sinc(half) R(yaw0 + half) (vx, vy).
    sinc = torch.sinc(half / math.pi)
    forward, lateral = vx * tau * sinc, vy * tau * sinc
    mid = yaw0 + half
    c, s = torch.cos(mid), torch.sin(mid)
    xy = xy0 + torch.stack((forward * c - lateral * s, forward * s + lateral * c), dim=-1)
    return xy, yaw


PATH_SAMPLES = 7
"""Points along a swing's horizontal path (at 1/8 .. 7/8 of it) where the ground is read for its clearance line."""


def clearance_line(lift: torch.Tensor, top: torch.Tensor, land: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
    """The ground line a swing's bump rides on at swing fraction ``s``: from the lift-off ground up to ``top`` (the
    highest ground along the path) through the first third of the swing, there through the middle third, down to
    the touch-down ground through the last (smoothstep ramps, so the foot's height and speed are continuous)."""
    def ramp(x: torch.Tensor) -> torch.Tensor:
        x = x.clamp(0.0, 1.0)
        return x * x * (3.0 - 2.0 * x)

    return lift + (top - lift) * ramp(3.0 * s) + (land - top) * ramp(3.0 * s - 2.0)


class ReferenceGenerator:
    def __init__(self, device: torch.device | str = "cpu"):
        self.gaits = GaitTable.build(device)
        self.path_fractions = torch.arange(1, PATH_SAMPLES + 1, device=device) / (PATH_SAMPLES + 1)

    @staticmethod
    def footholds(robots: RobotTensors, xy: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
        """World position (B, 4, 3) of each foot when its thigh joint is above it, the base at ``xy`` (B, 4, 2)
        with heading ``yaw`` (B, 4): the base pose at each leg's mid-stance time."""
        c, s = torch.cos(yaw), torch.sin(yaw)
        fx, fy = robots.foot_stance[..., 0], robots.foot_stance[..., 1]
        wx = xy[..., 0] + c * fx - s * fy
        wy = xy[..., 1] + s * fx + c * fy
        wz = robots.foot_radius[:, None].expand_as(wx)
        return torch.stack((wx, wy, wz), dim=-1)

    def __call__(self, robots: RobotTensors, cmd: Command, tau: torch.Tensor,
                 ground: Callable[[torch.Tensor], torch.Tensor] | None = None) -> Reference:
        """The reference at ``tau`` (B,); ``ground(xy)`` gives the ground height under points (B, ..., 2) of these
        rows (None: flat ground at z = 0)."""
        period = self.gaits.period[cmd.gait][:, None]  # (B, 1): every row its own gait
        duty = self.gaits.duty[cmd.gait][:, None]
        still = duty >= 1.0  # the stand gait: no swing
        swing_frac = 1.0 - duty
        g = cmd.gait_time0 + tau
        cycle = (g[:, None] / period + self.gaits.offsets[cmd.gait]) % 1.0  # (B, 4), swing first (Gait.cycle)
        in_swing = (cycle < swing_frac) & ~still
        safe_swing = torch.where(still, 1.0, swing_frac)
        phase = torch.where(still, math.pi / 2, torch.where(in_swing, -math.pi + math.pi * cycle / safe_swing,
                                                                  math.pi * (cycle - swing_frac) / duty))
        cycle_start = g[:, None] - cycle * period
        tau_land = cycle_start + (swing_frac + 0.5 * duty) * period - cmd.gait_time0[:, None]
        # One base-pose evaluation for the base now (column 0) and every leg's previous and next
        # mid-stance (columns 1-4 and 5-8): the reference runs on every step, so its op count matters.
        xy, yaw = base_pose(cmd, torch.cat((tau[:, None], tau_land - period, tau_land), dim=-1))
        land = self.footholds(robots, xy[:, 5:], yaw[:, 5:])
        land_ground = None if ground is None else ground(land[..., :2])
        if land_ground is not None:
            land = torch.cat((land[..., :2], (land[..., 2] + land_ground)[..., None]), dim=-1)
        foot_ground = land_ground
        lift = self.footholds(robots, xy[:, 1:5], yaw[:, 1:5])
        s = torch.clamp(cycle / safe_swing, 0.0, 1.0)[..., None]
        swing = lift + (land - lift) * s
        bump = robots.swing_height[:, None] * 0.5 * (1.0 - torch.cos(2 * math.pi * s[..., 0]))
        if ground is None:
            swing = torch.cat((swing[..., :2], (robots.foot_radius[:, None] + bump)[..., None]), dim=-1)
        else:
            lift_ground = ground(lift[..., :2])
            swing_ground = lift_ground + (land_ground - lift_ground) * s[..., 0]  # the base's support
            path = lift[..., None, :2] + (land - lift)[..., None, :2] * self.path_fractions[:, None]
            top = torch.maximum(ground(path).amax(-1), torch.maximum(lift_ground, land_ground))
            clear = clearance_line(lift_ground, top, land_ground, s[..., 0])
            swing = torch.cat((swing[..., :2], (robots.foot_radius[:, None] + clear + bump)[..., None]), -1)
            foot_ground = torch.where(in_swing, swing_ground, land_ground)
        feet = torch.where(in_swing[..., None], swing, land)
        yaw = yaw[:, 0]
        support = torch.zeros_like(yaw) if foot_ground is None else foot_ground.mean(-1)
        lift_z, vz = self._flight(cmd, cycle[:, 0], period[:, 0], duty[:, 0])
        c, s_ = torch.cos(yaw), torch.sin(yaw)
        # exactly 0 for a gait without sway (no branch on the weights: that would wait for a GPU every step)
        sway, sway_rate = self._sway(robots, self.gaits.sway_weights[cmd.gait], cycle, swing_frac, period)
        base_xy = xy[:, 0] + torch.stack((-s_ * sway, c * sway), dim=-1)
        # d/dt of R(yaw) (0, sway): R(yaw) (-wz sway, d sway / dt)
        forward, left = cmd.vx - cmd.wz * sway, cmd.vy + sway_rate
        base_pos = torch.cat((base_xy, (robots.nominal_height + support + lift_z)[:, None]), dim=-1)
        base_vel = torch.stack((forward * c - left * s_, forward * s_ + left * c, vz), dim=-1)
        return Reference(base_pos, yaw, base_vel, cmd.wz.clone(), torch.stack((forward, left, vz), dim=-1), feet,
                         (~in_swing).float(), phase, support)

    @staticmethod
    def _sway(robots: RobotTensors, weights: torch.Tensor, cycle: torch.Tensor, swing_frac: torch.Tensor,
              period: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The base's lateral sway (B,) in metres (to the left, heading frame) and its rate: ``Gait.sway_weights``
        in units of the stance's half width, the mean |y| of the four feet at the stance pose."""
        half_width = robots.foot_stance[..., 1].abs().mean(-1)
        angle = 2 * math.pi * (cycle - swing_frac / 2)
        sway = half_width * (weights * torch.cos(angle)).sum(-1)
        rate = -half_width * (weights * torch.sin(angle)).sum(-1) * 2 * math.pi / period[:, 0]
        return sway, rate

    def _flight(self, cmd: Command, cycle: torch.Tensor, period: torch.Tensor,
                duty: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Height (B,) of the base above its nominal one and its vertical speed, for the rows whose gait flies
        (module docstring; ``cycle``: the legs' shared cycle fraction, swing first); 0 for every other row."""
        flies = self.gaits.flight[cmd.gait]
        swing_frac = 1.0 - duty
        t_flight, t_stance = swing_frac * period, duty * period
        takeoff = GRAVITY * t_flight / 2
        airborne = cycle < swing_frac
        s = cycle * period  # time since take-off
        u = torch.clamp((cycle - swing_frac) / duty, 0.0, 1.0)  # stance fraction
        dip = takeoff * t_stance / math.pi
        z = torch.where(airborne, takeoff * s - 0.5 * GRAVITY * s * s, -dip * torch.sin(math.pi * u))
        vz = torch.where(airborne, takeoff - GRAVITY * s, -takeoff * torch.cos(math.pi * u))
        return torch.where(flies, z, 0.0), torch.where(flies, vz, 0.0)


GRAVITY = 9.81  # m/s^2: the flight arc's, and the weight the stance legs carry (gravity_offsets)


def feet_in_base(ref: Reference) -> torch.Tensor:
    """Reference feet (B, 4, 3) in the reference base frame (heading only, no roll or pitch)."""
    rel = ref.feet_pos - ref.base_pos[:, None, :]
    c, s = torch.cos(ref.base_yaw)[:, None], torch.sin(ref.base_yaw)[:, None]
    x = c * rel[..., 0] + s * rel[..., 1]
    y = -s * rel[..., 0] + c * rel[..., 1]
    return torch.stack((x, y, rel[..., 2]), dim=-1)


def reference_joint_angles(robots: RobotTensors, ref: Reference) -> torch.Tensor:
    """Joint angles (B, 12) that place the feet on the reference, by analytic leg IK."""
    p = feet_in_base(ref) - robots.hip_pos
    q = leg_ik(p, robots.hip_offset, robots.thigh_length[:, None], robots.calf_length[:, None], robots.knee)
    return q.reshape(q.shape[0], 12)


def gravity_offsets(robots: RobotTensors, ref: Reference, q: torch.Tensor) -> torch.Tensor:
    """PD target offsets (B, 12) that make the reference's stance legs at joint angles ``q`` (B, 12) carry the
    robot's weight: each stance foot pushes down with ``m g / n`` (``n`` feet in stance; none in a flight), which
    takes the joint torques ``J^T f`` (``J`` the foot's Jacobian in the base frame, the base level as the reference
    holds it), and a PD joint of stiffness ``kp`` gives them ``tau / kp`` behind its target. Played back without
    them, the stand of the 40 unseen test robots sits 1.5 cm (knees back) and 1.8 cm (the other layouts) below its
    nominal height on average; with them within 0.1 cm. Static only (the legs' own weight and the body's
    accelerations are not in it), with the robot's nominal mass and stiffness, not a randomized model's."""
    legs = q.reshape(-1, 4, 3)
    batch = legs.shape[0]
    lengths = (robots.thigh_length[:, None].expand(batch, 4).reshape(-1),
               robots.calf_length[:, None].expand(batch, 4).reshape(-1))
    jacobian = torch.func.vmap(torch.func.jacrev(leg_fk))(legs.reshape(-1, 3), robots.hip_offset.reshape(-1),
                                                          *lengths).reshape(batch, 4, 3, 3)
    stance = ref.contact.sum(-1, keepdim=True)
    down = -robots.mass[:, None] * GRAVITY * ref.contact / stance.clamp(min=1.0)  # (B, 4) N on each stance foot
    torque = jacobian[..., 2, :] * down[..., None]  # J^T f with f = (0, 0, down)
    return (torque / robots.kp[:, None, None]).reshape(batch, 12)
