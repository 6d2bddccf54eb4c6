"""The imitation reward (SPEC 7): a product of Gaussian kernels, each term kept for logging.

``r = (r_h r_v r_ee r_yawrate) (r_da r_slip r_rollpitch)``, each ``exp(-sum_i (e_i / sigma_i)^2)``. The
feet term averages the squared, sigma-scaled error over the four feet before the exponential. Every
term is 1 at zero error, so the per-step reward lies in (0, 1] and an episode of N steps collects at most N.

With ``EnvConfig.fall_penalty`` set, the environment subtracts it from the reward of the step a robot falls on
(the fall is the environment's to judge, not a kernel's). A product of kernels makes a fall cheap where the
kernels earn little: with the discount of SPEC 8 (0.95, a horizon of about 20 steps) a fall costs about 20 steps
of reward, and the joystick line's walk, pace, bound and pronk earned 0.01-0.07 a step (its trot 0.2) while their
falls per 1000 steps stayed where they were through 5 M samples of training (v12: walk 1.3-2.3, pace 1.4-2.8;
trot 0.5-0.7). Off in every preset: a penalty of 1 (v12 at 5 M samples, 5 M more) changed neither those falls
(over its last 2 M samples walk 1.36, pace 1.86, bound 1.02, pronk 0.61 per 1000 steps; v12 resumed for as many:
1.41, 1.99, 1.01, 0.70) nor the field's gait rows, and the stand drifted more (3.7 against 2.6 cm). What the gaits
lack is not a reason to stay up: commanded 0.5 m/s, v12 at 10 M samples walked, paced, bounded and pronked at 0.25,
0.05, -0.01 and 0.10 m/s (40 unseen robots, 5 s): stepping in place.

With ``RewardSigmas.swing_contact`` set, one more kernel follows the contact schedule, as walk-these-ways' gait
rewards do: ``exp(-sum_feet lift * contact / sigma)``, ``lift`` the reference swing's height as a fraction of
its apex (0 in stance and at lift-off and touch-down, 1 mid-swing) and ``contact`` 1 where the foot touches the
ground. A foot left down through the middle of its swing costs ``exp(-1 / sigma)``. Without it a policy that
stood while the reference walked, paced or bounded lost only the feet term's share of one raised foot, and the
policies trained on the planner's gaits did stand: after 27.6 M samples of the joystick preset, 86-93% of the
mid-swing samples (lift above one half) of the walk, pace, bound and pronk at 0.2 m/s had the foot down, 0.5%
of the trot's.

With ``RewardSigmas.stand_hold`` set, a standing robot (the ``stand`` gait) is held where it stood:
``exp(-(d / sigma)^2)``, ``d`` the horizontal distance of its base from where it was 1 s into its stand (the field
test's settling time: a robot walking at 1 m/s cannot stop where the command came); 1 before that and for every
other gait. Standing robots are not pushed (domain randomization's pushes) while the kernel is on. SPEC 7's
kernels compare velocities, and a creep of a few millimetres a second is invisible at their widths (0.3 m/s,
0.1 m/s for a foot's slip), yet over 10 s it is the drift a robot left standing must not have (the joystick
policy crept 10.6 cm in 10 s on average).

With ``RewardSigmas.stand_height`` set (beside ``stand_hold``), a settled standing base (from 1 s into its stand)
has that width for its height instead of SPEC 7's 5 cm. The stand must hold its height within 1 cm, and at 5 cm
the kernel hardly sees it: the joystick policy stood 1.2 cm off its nominal height (v9, field test), which cost
it 6% of the kernel, exp(-(1.2 / 5)^2) = 0.94.

With ``RewardSigmas.stand_centre`` set (beside ``stand_hold``), a settled standing base is asked to stand over the
centre of its feet: ``exp(-(c / sigma)^2)``, ``c`` the horizontal distance of the base from the mean of its four
feet (every robot's stance feet are centred under its base). A robot that stops from a walk brakes with its feet
ahead of it and then moves its base over them: the joystick line's v14 at 25 M samples, stopped from 0.4 m/s on
the 40 unseen robots, had its feet 3.2 cm (median) ahead of its base 1 s into the stand and 0.5-1.0 cm at 11 s,
and its base crept 2.9 cm forward in those 10 s; standing from the start, its feet were centred (-0.07 cm) and it
crept 0.8 cm. The hold kernel charges the creep once it has added up; this one charges the posture it comes
from, from the first settled step. SPEC 7's feet kernel sees neither: its horizontal width is 0.3 m.

With ``RewardSigmas.flight_vertical_vel`` set, a gait that flies (the pronk) has that width for the vertical base
velocity instead of 0.1 m/s. Its reference takes off at about 1 m/s and lands at as much (``motion/reference.py``),
so at 0.1 m/s the kernel is near zero wherever the robot's vertical speed misses the reference's by 0.2 m/s or
more, most of a cycle for any robot that does not already jump as high: the joystick policy's pronk earned 0.047
of it on average (0.008 reward per step; its trot 0.69), no gradient towards jumping.

With ``RewardSigmas.uneven_vertical`` set, rows on uneven ground (``Ground.uneven``: a height field with relief)
have the vertical widths of the base-velocity and feet kernels multiplied by it, and the slip kernel counts only
the feet that touch the ground. On flat ground the reference's heights are the robot's to follow; on terrain
they are a guess: the reference lands each foot on the surface at the planner's time and raises the base with
the ground under its feet, while a blind robot finds a step a little early or late and climbs by its own
rhythm. Measured on the terrain curriculum (laptop_terrain, 2.6 M samples): reward per step 0.053 against the
flat-ground layouts run's 0.367, most of it lost in the slip (mean kernel 0.23 against 0.61; it also charges a
foot the reference has down and the robot still carries in the air), the base velocity (0.36 against 0.73) and
the feet (0.57 against 0.90). Blind terrain policies reward clearance and contact slip rather than vertical tracking.

With ``RewardSigmas.swing_clearance`` set, rows on uneven ground have one more kernel, a one-sided clearance:
``exp(-mean_feet (max(0, bump - clearance) / sigma)^2)``, ``bump`` the reference swing's height above its ground
line at this phase (``swing_height * lift``; feet the reference has in stance count 0) and ``clearance`` the foot's
height above the highest ground under it and where its horizontal velocity takes it within
``envs.locomotion.CLEARANCE_LOOK_AHEAD_S``. A foot higher than its reference's bump costs nothing; one that swings
into a riser costs the riser's height. It reads the robot's own foot, not the reference's footholds, because a blind
robot meets a step early or late: widened for that reason (``uneven_vertical``), the feet kernel charged a foot 6.6
cm low (a 0.2 h0 riser of a Go1) only exp(-(0.066 / 0.15)^2) = 0.82, and the terrain policy v5 stubbed its front
feet on the first riser in 15 of its 39 falls on stairs up of 0.2 h0. Flat rows get 1 (SPEC 7's reward unchanged),
unless ``RewardSigmas.swing_clearance_flat``: the pace and the bound shuffle there, a foot below the field test's 1
cm of lift-off in the middle half of its swing in 0.30-0.38 of the pace's samples and 0.39-0.68 of the bound's (v74
at 0.2 and 0.5 m/s on the 10 knees-back test robots proportioned like real ones; the trot 0, the pronk 0.03-0.04),
and the feet kernel, a width of 5 cm both ways averaged with the stance feet, charges two swing feet 7 cm low only
exp(-2 (0.07 / 0.05)^2 / 4) = 0.38. Off in every preset: at 0.05 m, v5 continued for 3 M samples with it climbed
less than v5 continued without it (field success on 40 unseen robots: slopes up 15 degrees 0.600 against 0.950,
stairs up 0.1 h0 0.675 against 0.925, 0.2 h0 0.025 against 0.125; 11 of its 16 falls on the 15-degree slope with the
base sunk below 0.4 h0).

With ``RewardSigmas.roll`` set, the roll has that width in the roll-pitch kernel (the pitch keeps ``roll_pitch``).
The pace is where the joystick line falls (v22, 5 M samples from v14 at 25 M: survival 0.425 at 0.2 m/s on the 40
unseen robots, each of its 23 falls a tilt), on robots tall for their track (stance height over half the track above
3.15: survival 0.0-0.22 in every arm, 0.77-1.0 below). Their roll ratchets: within a few degrees for half a second
to a second, then a few degrees more each cycle, the same way, to 50 degrees 1.4-1.9 s in (3 such robots played at
0.2 m/s), with no joint near its torque limit (mean |torque| 5-20% of it on 8 robots, no step at it).
The discount's horizon is 0.4 s (SPEC 8's 0.95), so the fall's cost reaches back only once the roll is past 10-20
degrees, and at SPEC 7's 0.5 rad a roll of 5 degrees costs 3% of the kernel, of 10 degrees 11%: nothing asks for
the correction while it is small.

With ``RewardSigmas.base_vel_average`` set, the base-velocity kernel compares the base's and the reference's
heading-frame velocities each through the same exponential average, its time constant that many periods of the gait
in force (started at the reference's velocity with each episode, carried across command and gait changes): what it
then charges is the velocity made good over about a cycle, which a robot's own heave and sway within the cycle
hardly move. On the instants, at the joystick preset's widths (0.15 / 0.1 / 0.15 m/s forward, vertical, sideways;
vertical 0.5 on the pronk), the kernel vanished on the gaits the joystick line cannot learn: v51 on 64 of its
training robots at 0.3 m/s (5 s, no randomization) kept 0.19 of it walking, 0.15 pacing, 0.10 bounding, 0.43
pronking and 0.75 trotting, its base missing the reference's sway by 0.35 and 0.30 m/s sideways (root mean square;
the reference's own sway 0.30 and 0.33 m/s) and heaving 0.27 and 0.22 m/s pacing and bounding where the reference
holds its height. The product of kernels scales every other term's gradient by that factor. Through this average
with a time constant of one period (which keeps about 0.16 of a cycle's first harmonic, 1 / sqrt(1 + 4 pi^2)) the
same policy's steps keep 0.46 walking, 0.36 pacing, 0.14 bounding (its bound misses the reference's forward speed by
0.36 m/s on the instants: a real miss), 0.52 pronking and 0.89 trotting. Off in every preset: trained with it (v57,
one run, docs/results.md) the field test's gait rows were no better than its control's, within the spread between
seeds of one recipe.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from metaloco.envs.config import RewardSigmas


@dataclass
class RewardInputs:
    base_height: torch.Tensor  # (B,)
    ref_height: torch.Tensor  # (B,)
    base_vel_heading: torch.Tensor  # (B, 3) forward, vertical, sideways, in the heading frame
    ref_vel_heading: torch.Tensor  # (B, 3)
    yaw_rate: torch.Tensor  # (B,)
    ref_yaw_rate: torch.Tensor  # (B,)
    feet_heading: torch.Tensor  # (B, 4, 3) feet relative to the base, heading frame: forward, vertical, sideways
    ref_feet_heading: torch.Tensor  # (B, 4, 3)
    action: torch.Tensor  # (B, 12)
    prev_action: torch.Tensor  # (B, 12)
    feet_vel: torch.Tensor  # (B, 4, 2) horizontal foot velocities, world
    ref_contact: torch.Tensor  # (B, 4) 1 where the reference foot is in stance
    roll: torch.Tensor  # (B,)
    pitch: torch.Tensor  # (B,)
    feet_contact: torch.Tensor | None = None  # (B, 4) 1 where a foot touches the ground
    uneven: torch.Tensor | None = None  # (B,) bool: the row's ground has relief
    ref_lift: torch.Tensor | None = None  # (B, 4) the reference swing's height over its apex, in [0, 1]
    hold_error: torch.Tensor | None = None  # (B,) m: a standing base's distance from where it stood; 0 if moving
    centre_error: torch.Tensor | None = None  # (B,) m: a held base's distance from the centre of its feet; 0 if not
    held: torch.Tensor | None = None  # (B,) bool: a standing base past its settling time (the hold applies)
    flight: torch.Tensor | None = None  # (B,) bool: the row's gait flies (Gait.flight)
    feet_clearance: torch.Tensor | None = None  # (B, 4) m: each foot's height above the ground under and ahead of it
    ref_bump: torch.Tensor | None = None  # (B, 4) m: the reference swing's height above its ground line
    base_vel_average: torch.Tensor | None = None  # (B, 3) base_vel_heading averaged (RewardSigmas.base_vel_average)
    ref_vel_average: torch.Tensor | None = None  # (B, 3) ref_vel_heading through the same average


def reward_terms(x: RewardInputs, s: RewardSigmas) -> dict[str, torch.Tensor]:
    """Each kernel, (B,) in (0, 1]."""
    vel_sigma = x.base_vel_heading.new_tensor(s.base_vel)
    if s.flight_vertical_vel is not None:
        vertical = torch.where(x.flight, s.flight_vertical_vel, s.base_vel[1])
        vel_sigma = torch.stack((vel_sigma[0].expand_as(vertical), vertical, vel_sigma[2].expand_as(vertical)), -1)
    feet_sigma = x.feet_heading.new_tensor(s.feet_pos)
    stance = x.ref_contact
    if s.uneven_vertical is not None:
        scale = torch.where(x.uneven, s.uneven_vertical, 1.0)
        widen = torch.stack((torch.ones_like(scale), scale, torch.ones_like(scale)), -1)  # (B, 3)
        vel_sigma, feet_sigma = vel_sigma * widen, feet_sigma * widen[:, None, :]
        stance = stance * torch.where(x.uneven[:, None], x.feet_contact, 1.0)
    base_vel, ref_vel = x.base_vel_heading, x.ref_vel_heading
    if s.base_vel_average is not None:
        if x.base_vel_average is None or x.ref_vel_average is None:
            raise ValueError("RewardSigmas.base_vel_average needs the averaged velocities in RewardInputs "
                             "(base_vel_average, ref_vel_average: LocomotionEnv._averaged_velocities)")
        base_vel, ref_vel = x.base_vel_average, x.ref_vel_average
    feet_err = (((x.feet_heading - x.ref_feet_heading) / feet_sigma) ** 2).sum(-1).mean(-1)
    slip = ((x.feet_vel**2).sum(-1) * stance).sum(-1) / s.feet_slip**2
    roll_sigma = s.roll_pitch if s.roll is None else s.roll
    height_sigma = s.base_height if s.stand_height is None else torch.where(x.held, s.stand_height, s.base_height)
    terms = {
        "base_height": torch.exp(-(((x.base_height - x.ref_height) / height_sigma) ** 2)),
        "base_vel": torch.exp(-(((base_vel - ref_vel) / vel_sigma) ** 2).sum(-1)),
        "feet_pos": torch.exp(-feet_err),
        "yaw_rate": torch.exp(-(((x.yaw_rate - x.ref_yaw_rate) / s.yaw_rate) ** 2)),
        "action_rate": torch.exp(-(((x.action - x.prev_action) / s.action_rate) ** 2).sum(-1)),
        "feet_slip": torch.exp(-slip),
        "roll_pitch": torch.exp(-(x.roll / roll_sigma) ** 2 - (x.pitch / s.roll_pitch) ** 2),
    }
    if s.swing_contact is not None:
        terms["swing_contact"] = torch.exp(-(x.ref_lift * x.feet_contact).sum(-1) / s.swing_contact)
    if s.swing_clearance is not None:
        short = torch.clamp(x.ref_bump - x.feet_clearance, min=0.0) / s.swing_clearance
        short = torch.where(x.ref_bump > 0, short, 0.0)
        charged = x.uneven | s.swing_clearance_flat
        terms["swing_clearance"] = torch.where(charged, torch.exp(-(short**2).mean(-1)), 1.0)
    if s.stand_hold is not None:
        terms["stand_hold"] = torch.exp(-((x.hold_error / s.stand_hold) ** 2))
    if s.stand_centre is not None:
        terms["stand_centre"] = torch.exp(-((x.centre_error / s.stand_centre) ** 2))
    return terms


def total_reward(terms: dict[str, torch.Tensor]) -> torch.Tensor:
    out = None
    for value in terms.values():
        out = value if out is None else out * value
    return out
