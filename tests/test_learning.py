"""Recurrent PPO: sequence replay, a memory task, training, checkpoints and resume."""

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time

import pytest
import torch

from metaloco import MetalocoError
from metaloco.config import TrainConfig, preset
from metaloco.learning.averaging import WeightAverage
from metaloco.learning.checkpoint import load_checkpoint, policy_from_checkpoint, save_checkpoint
from metaloco.learning.policies import ActorCritic, PolicyConfig
from metaloco.learning.ppo import PPO, PPOConfig
from metaloco.learning.runner import Trainer, collect_rollout
from metaloco.learning.storage import RolloutStorage


@pytest.mark.parametrize("arch", ["gru", "mlp_hist", "mlp"])
def test_sequence_replay_reproduces_collection_exactly(arch):
    torch.manual_seed(0)
    T, B, D = 32, 5, 7
    policy = ActorCritic(PolicyConfig(arch=arch, hidden_sizes=(16,), history_length=4), D, 2)
    obs = torch.randn(T, B, D)
    starts = torch.zeros(T, B, dtype=torch.bool)
    starts[0, :2] = True
    starts[5, 1] = starts[20, 1] = starts[9, 3] = starts[16, 4] = starts[17, 0] = True
    storage = RolloutStorage(T, B, D, 2, policy.state_size)
    state = torch.randn(B, policy.state_size)  # a state carried over from an earlier rollout
    means, values = [], []
    with torch.no_grad():
        for t in range(T):
            state = state * (~starts[t]).float()[:, None]
            mean, value, next_state = policy.step(obs[t], state)
            storage.add(obs[t], state, starts[t], mean, torch.zeros(B), value, torch.zeros(B), torch.zeros(B))
            means.append(mean)
            values.append(value)
            state = next_state
        storage.compute_returns(torch.zeros(B), 0.9, 0.9)
        batch = storage.sequences(16)
        replay_mean, replay_value = policy.sequence(batch.obs, batch.state0, batch.starts)
    # Column n of the batch is chunk n // B of environment n % B.
    step_mean = torch.stack(means).reshape(2, 16, B, 2).transpose(0, 1).reshape(16, 2 * B, 2)
    step_value = torch.stack(values).reshape(2, 16, B).transpose(0, 1).reshape(16, 2 * B)
    assert torch.allclose(replay_mean, step_mean, atol=1e-5)
    assert torch.allclose(replay_value, step_value, atol=1e-5)
    assert torch.equal(batch.state0[B:], storage.states[16])  # second chunk starts from the stored state


class CueTask:
    """A task only memory solves: a cue (+1 or -1) shows at the first step of each episode only; every step
    pays ``exp(-(a - cue)^2)``. Without memory the best constant is a = 0 after the first step."""

    def __init__(self, n: int, length: int = 8, seed: int = 0):
        self.n, self.length = n, length
        self.gen = torch.Generator().manual_seed(seed)
        self.t = torch.zeros(n, dtype=torch.long)
        self.cue = torch.zeros(n)

    def _obs(self):
        first = (self.t == 0).float()
        return torch.stack((self.cue * first, first), dim=-1)

    def reset(self):
        self.cue = torch.randint(0, 2, (self.n,), generator=self.gen).float() * 2 - 1
        self.t.zero_()
        return self._obs()

    def step(self, action):
        reward = torch.exp(-((action[:, 0] - self.cue) ** 2))
        self.t += 1
        done = self.t >= self.length
        terminal = self._obs()
        new_cue = torch.randint(0, 2, (self.n,), generator=self.gen).float() * 2 - 1
        self.cue = torch.where(done, new_cue, self.cue)
        self.t = torch.where(done, torch.zeros_like(self.t), self.t)
        info = {"timeout": torch.zeros(self.n, dtype=torch.bool), "meta_reset": done, "terminal_obs": terminal}
        return self._obs(), reward, done, info


def _train_cue(arch: str, iterations: int = 60) -> float:
    torch.manual_seed(0)
    env = CueTask(64)
    policy = ActorCritic(PolicyConfig(arch=arch, hidden_sizes=(32, 32), init_log_std=-0.5), 2, 1)
    ppo = PPO(policy, PPOConfig(learning_rate=3e-3, rollout_steps=16, gamma=0.5, entropy_coef=0.0))
    storage = RolloutStorage(16, 64, 2, 1, policy.state_size)
    obs, state = env.reset(), policy.initial_state(64)
    starts = torch.ones(64, dtype=torch.bool)
    for _ in range(iterations):
        obs, state, starts = collect_rollout(policy, env, storage, obs, state, starts, 0.5, 0.9)
        ppo.update(storage)
    return float(storage.rewards.mean())


def test_gru_solves_a_memory_task_the_mlp_cannot():
    gru, mlp = _train_cue("gru"), _train_cue("mlp")
    assert mlp < 0.55  # a = 0 pays exp(-1) = 0.37 after the first step
    assert gru > mlp + 0.2


def _adapted_rates(desired_kl: float, iterations: int = 3) -> list[float]:
    torch.manual_seed(0)
    env = CueTask(32)
    policy = ActorCritic(PolicyConfig(arch="gru", hidden_sizes=(16,), init_log_std=-0.5), 2, 1)
    ppo = PPO(policy, PPOConfig(learning_rate=3e-4, rollout_steps=16, desired_kl=desired_kl, epochs=2,
                                learning_rate_bounds=(1e-5, 1e-3)))
    storage = RolloutStorage(16, 32, 2, 1, policy.state_size)
    obs, state = env.reset(), policy.initial_state(32)
    starts = torch.ones(32, dtype=torch.bool)
    rates = []
    for _ in range(iterations):
        obs, state, starts = collect_rollout(policy, env, storage, obs, state, starts, 0.5, 0.9)
        rates.append(ppo.update(storage)["learning_rate"])
    return rates


def test_adaptive_learning_rate_follows_the_kl_to_its_bounds():
    """An adaptive rate starts at its lower bound (1e-5 here, not the configured 3e-4); a target KL no update
    reaches multiplies it by 1.5 per minibatch up to the upper bound; one no update can stay under keeps it at the
    lower bound; without a target the rate stays as configured. The KL is the one measured in the minibatch's
    forward pass: the first of an update reads the collecting policy (KL 0, up once), the other 7 of 2 epochs x 4
    minibatches read a moved one (down)."""
    assert _adapted_rates(1e6, 1)[0] == pytest.approx(1e-5 * 1.5**8)
    assert _adapted_rates(1e6, 2)[-1] == pytest.approx(1e-3)
    assert _adapted_rates(1e-12, 1)[0] == pytest.approx(1e-5)
    assert _adapted_rates(1e-12)[-1] == pytest.approx(1e-5)
    torch.manual_seed(0)
    fixed = PPO(ActorCritic(PolicyConfig(arch="gru", hidden_sizes=(16,)), 2, 1), PPOConfig(learning_rate=3e-4))
    assert fixed.optimizer.param_groups[0]["lr"] == 3e-4 and fixed.cfg.desired_kl is None


def _smoke_cfg(samples_iterations: int) -> TrainConfig:
    cfg = preset("smoke", "gru")
    cfg.total_samples = cfg.samples_per_iteration * samples_iterations
    return cfg


def test_checkpoint_round_trip_weights_only(tmp_path):
    trainer = Trainer(_smoke_cfg(1), tmp_path / "run", log_tensorboard=False)
    trainer.train(progress=False)
    data = torch.load(tmp_path / "run" / "checkpoint.pt", weights_only=True)
    assert data["progress"]["iteration"] == 1 and data["arch"] == "gru" and len(data["robots"]) == 4
    policy, cfg = policy_from_checkpoint(data)
    obs = torch.randn(3, 56)
    for a, b in zip(policy.actor_step(obs, torch.zeros(3, 16)), trainer.policy.actor_step(obs, torch.zeros(3, 16))):
        assert torch.equal(a, b)
    assert json.loads((tmp_path / "run" / "config.json").read_text())["policy"]["arch"] == "gru"


def test_a_resumed_run_staggers_its_episodes_and_a_fresh_one_does_not(tmp_path):
    """A resumed run restarts every environment at once; staggered time limits keep them out of lockstep."""
    trainer = Trainer(_smoke_cfg(1), tmp_path / "run", log_tensorboard=False)
    trainer.train(progress=False)
    full = trainer.cfg.env.episode_length
    assert (trainer.env.time_limit == full).all()
    resumed = Trainer(_smoke_cfg(1), tmp_path / "run", resume=True, log_tensorboard=False,
                      total_samples=2 * trainer.cfg.samples_per_iteration)
    resumed.train(progress=False)
    running = resumed.env.time_limit < full  # first episodes still running at their drawn limits
    assert running.any() and len(resumed.env.time_limit[running].unique()) > 1


def test_bad_checkpoints_give_clear_errors(tmp_path):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(MetalocoError, match="not a readable metaloco checkpoint"):
        load_checkpoint(bad)
    with pytest.raises(MetalocoError, match="not found"):
        load_checkpoint(tmp_path / "missing.pt")
    cfg = _smoke_cfg(1)
    policy = ActorCritic(cfg.policy, 56, 12)
    path = tmp_path / "gru.pt"
    save_checkpoint(path, policy, None, cfg, [], {"iteration": 0, "samples": 0, "wall_time": 0.0})
    with pytest.raises(MetalocoError, match="holds a 'gru' policy, not 'mlp'"):
        policy_from_checkpoint(load_checkpoint(path), expect_arch="mlp")
    data = load_checkpoint(path)
    data["config"]["policy"]["arch"] = "mlp"  # weights of one architecture under another's config
    with pytest.raises(MetalocoError, match="do not fit"):
        policy_from_checkpoint(data)


def test_smoke_training_raises_the_reward(tmp_path):
    cfg = _smoke_cfg(30)
    cfg.snapshot_minutes = (1e-6, 1e6)  # one crossed in the first iteration, one never
    trainer = Trainer(cfg, tmp_path / "run", log_tensorboard=False)
    trainer.train(progress=False)
    lines = [json.loads(x) for x in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    assert len(lines) == 30
    snapshots = sorted(p.name for p in (tmp_path / "run" / "snapshots").iterdir())
    assert snapshots == ["1e-06min.pt"]
    assert load_checkpoint(tmp_path / "run" / "snapshots" / "1e-06min.pt")["progress"]["iteration"] == 1
    rewards = [x["step_reward"] for x in lines if x["step_reward"] is not None]  # None: no episode ended
    first = sum(rewards[:5]) / 5
    last = sum(rewards[-5:]) / 5
    assert last > 1.5 * first


def test_killed_run_resumes_from_its_checkpoint(tmp_path):
    run = tmp_path / "run"
    cmd = [sys.executable, "-m", "metaloco.cli", "train", "--preset", "smoke", "--samples", str(64 * 32 * 12),
           "--out", str(run), "--checkpoint-minutes", "0.02", "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline:
        if (run / "checkpoint.pt").exists() and load_checkpoint(run / "checkpoint.pt")["progress"]["iteration"] >= 2:
            break
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    saved = load_checkpoint(run / "checkpoint.pt")["progress"]["iteration"]
    assert 2 <= saved < 12
    done = subprocess.run(cmd + ["--resume", "--json"], capture_output=True, text=True, check=True)
    assert json.loads(done.stdout)["iterations"] == 12
    iterations = [json.loads(x)["iteration"] for x in (run / "metrics.jsonl").read_text().splitlines()]
    assert iterations == list(range(1, 13))  # nothing lost, nothing twice
    again = subprocess.run(cmd, capture_output=True, text=True)
    assert again.returncode == 2 and "already holds a run" in again.stderr


def test_resume_takes_new_snapshot_and_checkpoint_times(tmp_path):
    from typer.testing import CliRunner

    from metaloco.cli import app

    run = tmp_path / "run"
    Trainer(_smoke_cfg(2), run, log_tensorboard=False).train(progress=False)
    trained = load_checkpoint(run / "checkpoint.pt")["progress"]["wall_time"] / 60
    resume = ["train", "--preset", "smoke", "--out", str(run), "--resume", "--samples", str(64 * 32 * 3),
              "--no-progress"]
    before = (run / "config.json").read_text()
    refused = CliRunner().invoke(app, resume + ["--snapshot-minutes", f"{trained / 2!r},1e6"])  # main() exits 2 on it
    assert isinstance(refused.exception, MetalocoError) and "have passed" in str(refused.exception)
    assert (run / "config.json").read_text() == before
    minutes = trained * (1 + 1e-9)  # passed in the next iteration
    result = CliRunner().invoke(app, resume + ["--snapshot-minutes", f"{minutes!r},1e6", "--checkpoint-minutes", "7"])
    assert result.exit_code == 0, result.output
    assert [p.name for p in (run / "snapshots").iterdir()] == [f"{minutes:g}min.pt"]
    assert load_checkpoint(run / "snapshots" / f"{minutes:g}min.pt")["progress"]["iteration"] == 3
    saved = json.loads((run / "config.json").read_text())
    assert saved["snapshot_minutes"] == [minutes, 1e6] and saved["checkpoint_minutes"] == 7.0
    assert list(load_checkpoint(run / "checkpoint.pt")["config"]["snapshot_minutes"]) == [minutes, 1e6]
    with pytest.raises(MetalocoError, match="set a resumed run's"):
        Trainer(_smoke_cfg(2), tmp_path / "new", log_tensorboard=False, snapshot_minutes=(1.0,))


def test_a_widened_warm_start_acts_as_its_source_and_resumes_its_cloning(tmp_path):
    Trainer(_smoke_cfg(1), tmp_path / "source", log_tensorboard=False).train(progress=False)
    source = tmp_path / "source" / "checkpoint.pt"
    cfg = _smoke_cfg(1)
    cfg.policy = dataclasses.replace(cfg.policy, hidden_sizes=(320, 128, 80), gru_size=24)
    cfg.init_from, cfg.cloning.samples = str(source), cfg.samples_per_iteration * 3
    trainer = Trainer(cfg, tmp_path / "wide", log_tensorboard=False)
    old = policy_from_checkpoint(load_checkpoint(source))[0]
    obs = torch.randn(5, cfg.env.obs_dim)
    with torch.no_grad():
        want = old.actor_step(obs, torch.zeros(5, old.actor_state_size))[0]
        got = trainer.policy.actor_step(obs, torch.zeros(5, trainer.policy.actor_state_size))[0]
    assert torch.allclose(got, want, atol=1e-5)
    assert trainer.policy.actor.mlp[0].weight.shape[0] == 320
    trainer.train(progress=False)  # one iteration of cloning, which goes on after the resume
    resumed = Trainer(cfg, tmp_path / "wide", resume=True, log_tensorboard=False, total_samples=cfg.total_samples * 2)
    assert resumed.cloning is not None  # its teacher, grown again from the source, has the digest it began with
    bad = dataclasses.replace(cfg, init_from=str(source))
    bad.policy = dataclasses.replace(cfg.policy, hidden_sizes=(320, 64, 80))
    with pytest.raises(MetalocoError, match=f"--init-from {source}: a policy of hidden layers"):
        Trainer(bad, tmp_path / "narrower", log_tensorboard=False)


@pytest.mark.parametrize("option, value, message", [("--snapshot-minutes", "ten", "comma-separated numbers"),
                                                    ("--snapshot-minutes", "30,-1", "must be positive"),
                                                    ("--checkpoint-minutes", "0", "must be positive")])
def test_cli_train_rejects_bad_snapshot_and_checkpoint_minutes(tmp_path, option, value, message):
    from typer.testing import CliRunner

    from metaloco.cli import app

    result = CliRunner().invoke(app, ["train", "--preset", "smoke", option, value, "--out", str(tmp_path / "run")])
    assert result.exit_code == 2 and message in result.output
    assert not (tmp_path / "run").exists()


def test_cli_train_sets_the_discount_and_advantage_groups_of_a_new_run_only(tmp_path):
    from typer.testing import CliRunner

    from metaloco.cli import app

    run = tmp_path / "run"
    result = CliRunner().invoke(app, ["train", "--preset", "smoke", "--gamma", "0.99", "--advantage-by-gait",
                                      "--samples", "2048", "--no-progress", "--out", str(run)])
    assert result.exit_code == 0, result.output
    ppo = json.loads((run / "config.json").read_text())["ppo"]
    assert ppo["gamma"] == 0.99 and ppo["advantage_by_gait"] is True
    for args, message in ((["--gamma", "1"], "--gamma must lie in (0, 1), got 1.0"),
                          (["--gamma", "0.9", "--resume"], "a resumed run keeps its own"),
                          (["--advantage-by-gait", "--resume"], "a resumed run keeps its own")):
        result = CliRunner().invoke(app, ["train", "--preset", "smoke", "--out", str(run), *args])
        assert result.exit_code == 2 and message in result.output


def test_a_setting_by_its_path_is_parsed_by_its_type_and_checked_by_its_config():
    from metaloco import MetalocoError
    from metaloco.config import preset, with_setting

    cfg = preset("laptop_terrain")
    out = with_setting(cfg, "env.sigmas.swing_clearance", "0.05")
    out = with_setting(out, "env.episode_length", "256")
    out = with_setting(out, "env.sigmas.base_vel", "0.2, 0.1,0.2")
    out = with_setting(out, "env.terrain.kinds", "flat,stairs_up")
    out = with_setting(out, "ppo.advantage_by_gait", "true")
    out = with_setting(out, "init_std", "none")
    assert (out.env.sigmas.swing_clearance, out.env.episode_length, out.env.sigmas.base_vel) == (0.05, 256,
                                                                                               (0.2, 0.1, 0.2))
    assert out.env.terrain.kinds == ("flat", "stairs_up") and out.ppo.advantage_by_gait and out.init_std is None
    assert cfg.env.sigmas.swing_clearance is None and cfg.env.episode_length == 128  # the preset is untouched
    for path, text, message in (("env.wobble", "1", "no setting 'wobble' in EnvConfig"),
                                ("env", "1", "'env' is a group of settings"),
                                ("env.episode_length", "x", "'x' is not of type int"),
                                ("env.sigmas.base_vel", "1,2", "takes 3 comma-separated values, got 2"),
                                ("env.sigmas.feet_slip", "none", "'feet_slip' cannot be none"),
                                ("env.sigmas.feet_slip", "-1", "feet_slip must be positive"),
                                ("env.terrain.kinds", "flat,lava", "unknown terrain kinds: lava"),
                                ("ppo.advantage_by_gait", "yes", "'yes' is not of type bool")):
        with pytest.raises(MetalocoError, match=message):
            with_setting(cfg, path, text)


def test_cli_train_takes_settings_by_path_for_a_new_run_only(tmp_path):
    from typer.testing import CliRunner

    from metaloco.cli import app

    run = tmp_path / "run"
    result = CliRunner().invoke(app, ["train", "--preset", "smoke", "--set", "env.sigmas.swing_clearance=0.05",
                                      "--set", "env.episode_length=64", "--samples", "2048", "--no-progress",
                                      "--out", str(run)])
    assert result.exit_code == 0, result.output
    env = json.loads((run / "config.json").read_text())["env"]
    assert env["sigmas"]["swing_clearance"] == 0.05 and env["episode_length"] == 64
    for args, message in ((["--set", "env.episode_length"], "expected PATH=VALUE"),
                          (["--set", "env.sigmas.stand_height=0.01"], "set stand_hold too"),
                          (["--set", "env.episode_length=64", "--resume"], "a resumed run keeps its own")):
        result = CliRunner().invoke(app, ["train", "--preset", "smoke", "--out", str(tmp_path / "other"), *args])
        assert result.exit_code == 2 and message in result.output, (args, result.output)
    assert not (tmp_path / "other").exists()


def test_advantages_standardized_within_each_gait():
    from metaloco.learning.distributed import World
    from metaloco.learning.ppo import standardized, standardized_by_group

    x = torch.tensor([[1.0, 3.0, 10.0], [20.0, 30.0, 7.0]])
    groups = torch.tensor([[0, 0, 2], [2, 2, 4]])  # gait 1 and 3 have no rows; gait 4 has one
    out = standardized_by_group(x, groups, 6, World())
    assert out.flatten().tolist() == pytest.approx([-0.7071068, 0.7071068, -1.0, 0.0, 1.0, 0.0], abs=1e-6)
    with pytest.raises(ValueError, match=r"group indices must lie in \[0, 6\), got 0..6"):
        standardized_by_group(x, torch.tensor([[0, 0, 2], [2, 2, 6]]), 6, World())
    whole = standardized(x, World())
    assert whole.mean().item() == pytest.approx(0.0, abs=1e-6) and whole.std().item() == pytest.approx(1.0)


def test_a_grouped_rollout_keeps_each_rows_gait_and_ppo_needs_it():
    from metaloco.envs.locomotion import LocomotionEnv
    from metaloco.motion.reference import gait_index
    from metaloco.robots.spec import load_template

    cfg = preset("laptop_joystick").env
    env = LocomotionEnv([load_template("go1")], dataclasses.replace(cfg, num_envs=3, threads=1))
    gaits = torch.tensor([gait_index(g) for g in ("trot", "pace", "walk")])
    env.set_commands(torch.full((3,), 0.3), torch.zeros(3), gait=gaits)
    obs = env.reset()
    policy = ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12)
    storage = RolloutStorage(16, 3, env.cfg.critic_obs_dim, 12, policy.state_size, grouped=True)
    collect_rollout(policy, env, storage, obs, policy.initial_state(3), torch.ones(3, dtype=torch.bool), 0.95, 0.95)
    env.close()
    assert storage.groups.tolist() == [gaits.tolist()] * 16
    batch = storage.sequences(16)
    assert torch.equal(batch.groups, storage.groups) and torch.equal(batch.select(torch.tensor([2])).groups,
                                                                     storage.groups[:, 2:])
    ppo_cfg = PPOConfig(advantage_by_gait=True, rollout_steps=16, sequence_length=16, minibatches=1)
    PPO(policy, ppo_cfg).update(storage)  # runs on the grouped storage
    plain = RolloutStorage(16, 3, env.cfg.critic_obs_dim, 12, policy.state_size)
    plain.compute_returns(torch.zeros(3), 0.95, 0.95)
    with pytest.raises(ValueError, match="keeps each step's gait"):
        PPO(policy, ppo_cfg).update(plain)


def test_per_group_records_divide_each_groups_sums_by_its_own_steps():
    from metaloco.learning.runner import _per_group

    totals = {"group_sum/gait/reward/trot": 30.0, "group_sum/gait/steps/trot": 60.0,
              "group_sum/gait/falls/trot": 3.0, "group_sum/gait/reward/walk": 0.0, "group_sum/gait/steps/walk": 0.0,
              "group_sum/gait/falls/walk": 0.0, "group_sum/layout/reward/facing": 6.0,
              "group_sum/layout/steps/facing": 20.0, "group_sum/layout/falls/facing": 0.0, "steps": 60.0}
    assert _per_group(totals) == {"gait/trot/step_reward": 0.5, "gait/trot/falls_per_1k_steps": 50.0,
                                  "layout/facing/step_reward": 0.3, "layout/facing/falls_per_1k_steps": 0.0}


@pytest.mark.parametrize("arch", ["gru", "mlp"])
def test_refitted_statistics_leave_the_policy_unchanged_where_neither_clips_and_unclip_the_rest(arch):
    torch.manual_seed(0)
    D, P = 6, 2  # observation and privileged inputs
    policy = ActorCritic(PolicyConfig(arch=arch, hidden_sizes=(16,)), D, 3, privileged_dim=P)
    policy.normalizer.update(torch.randn(100_000, D + P) * 0.5)  # the warm start's narrow statistics
    count = float(policy.normalizer.count)
    new = torch.randn(4096, D + P) * 2.0 + 3.0  # a new distribution, mostly beyond the old clip of 10 std
    inside = torch.randn(5, 8, D + P) * 0.3 + 1.0  # within the clip under both statistics
    state = torch.randn(8, policy.state_size) * 0.5 if arch == "gru" else torch.zeros(8, 0)
    starts = torch.zeros(5, 8, dtype=torch.bool)
    with torch.no_grad():
        before = policy.sequence(inside, state, starts), policy.step(inside[0], state)
        far = inside[0].clone()
        far[:, 0] = 12.0  # 24 old std from the old mean: clipped, as 14 is
        far_2 = far.clone()
        far_2[:, 0] = 14.0
        assert torch.equal(policy.actor_step(far, state[:, :policy.actor_state_size])[0],
                           policy.actor_step(far_2, state[:, :policy.actor_state_size])[0])
        old_mean, old_var = policy.normalizer.mean.clone(), policy.normalizer.var.clone()
        policy.refit_normalizer(new)
        after = policy.sequence(inside, state, starts), policy.step(inside[0], state)
    for a, b in zip((*before[0], *before[1]), (*after[0], *after[1])):
        assert torch.allclose(a, b, atol=1e-5)
    # pooled at equal weight with the batch; the count kept
    batch_mean, batch_var = new.mean(0), new.var(0, unbiased=False)
    assert torch.allclose(policy.normalizer.mean, (old_mean + batch_mean) / 2, atol=1e-6)
    assert torch.allclose(policy.normalizer.var, (old_var + batch_var) / 2 + (old_mean - batch_mean) ** 2 / 4,
                          atol=1e-5)
    assert float(policy.normalizer.count) == count
    with torch.no_grad():  # the input the old statistics clipped now reaches the policy
        a = policy.actor_step(far, state[:, :policy.actor_state_size])[0]
        b = policy.actor_step(far_2, state[:, :policy.actor_state_size])[0]
    assert not torch.allclose(a, b)


def test_refitting_needs_a_warm_start_and_a_policy_that_can_absorb_it(tmp_path):
    with pytest.raises(MetalocoError, match="not supported"):
        ActorCritic(PolicyConfig(arch="mlp_hist", history_length=2), 4, 2).refit_normalizer(torch.randn(10, 4))
    cfg = _smoke_cfg(1)
    cfg.refit_normalizer = True
    with pytest.raises(MetalocoError, match="give --init-from"):
        Trainer(cfg, tmp_path / "fresh", log_tensorboard=False)
    assert not (tmp_path / "fresh").exists()  # a refused run writes nothing
    source = Trainer(_smoke_cfg(1), tmp_path / "source", log_tensorboard=False)
    source.train(progress=False)
    source_stats = load_checkpoint(tmp_path / "source" / "checkpoint.pt")["policy"]
    counts = {}
    for refit in (False, True):
        cfg = _smoke_cfg(1)
        cfg.init_from, cfg.refit_normalizer = str(tmp_path / "source" / "checkpoint.pt"), refit
        run = Trainer(cfg, tmp_path / f"refit_{refit}", log_tensorboard=False)
        run.train(progress=False)
        counts[refit] = float(run.policy.normalizer.count)
        assert (run.env.time_limit == cfg.env.episode_length).all()  # a new run, refitted or not: not staggered
        assert not torch.allclose(run.policy.normalizer.mean, source_stats["normalizer.mean"])
    # refitted: the warm start's count kept; otherwise the first observations and the rollout are counted in
    assert counts[True] == float(source_stats["normalizer.count"])
    assert counts[False] == counts[True] + cfg.env.num_envs + cfg.samples_per_iteration


def test_weight_average_is_the_exponential_moving_average_of_every_tensor():
    cfg = _smoke_cfg(1)
    policy = ActorCritic(cfg.policy, 56, 12)
    w0 = {k: v.clone() for k, v in policy.state_dict().items()}
    average = WeightAverage(policy, 0.75)
    steps = []
    for scale in (2.0, -3.0):
        with torch.no_grad():
            for p in policy.parameters():
                p.add_(scale * torch.ones_like(p))
            policy.normalizer.count.fill_(float(policy.normalizer.count) + 10.0)
        steps.append({k: v.clone() for k, v in policy.state_dict().items()})
        average.update(policy)
    for key, first in w0.items():
        expected = 0.75 * (0.75 * first + 0.25 * steps[0][key]) + 0.25 * steps[1][key]
        assert torch.allclose(average.state[key], expected, atol=1e-6), key
    assert float(average.state["normalizer.count"]) == 0.25 * 0.75 * 10.0 + 0.25 * 20.0
    for bad in (0.0, 1.0, -0.5, 1.5):
        with pytest.raises(MetalocoError, match=r"decay per iteration in \(0, 1\)"):
            WeightAverage(policy, bad)
    other = ActorCritic(dataclasses.replace(cfg.policy, gru_size=8), 56, 12)
    with pytest.raises(MetalocoError, match="does not fit this run's policy"):
        average.load(other.state_dict())


def _train_recording(cfg, run_dir, **kwargs):
    """Train, returning the trainer and the policy's weights each time the average took them."""
    trainer = Trainer(cfg, run_dir, log_tensorboard=False, **kwargs)
    seen = []
    update = trainer.average.update
    trainer.average.update = lambda policy: (seen.append({k: v.clone() for k, v in policy.state_dict().items()}),
                                             update(policy))
    start = {k: v.clone() for k, v in trainer.average.state.items()}
    trainer.train(progress=False)
    return trainer, start, seen


def test_a_run_acts_with_its_weight_average_trains_its_iterate_and_resumes_both(tmp_path):
    cfg = _smoke_cfg(2)
    cfg.weight_average = 0.5
    trainer, w0, seen = _train_recording(cfg, tmp_path / "run")
    assert len(seen) == 2
    data = load_checkpoint(tmp_path / "run" / "checkpoint.pt")
    for key in w0:
        expected = 0.25 * w0[key] + 0.25 * seen[0][key] + 0.5 * seen[1][key]
        assert torch.allclose(data["average"][key], expected, atol=1e-6), key
        assert torch.equal(data["policy"][key], seen[1][key])  # the iterate, which a resume trains on
    acting, _ = policy_from_checkpoint(data)
    assert torch.equal(acting.state_dict()["actor.mlp.0.weight"], data["average"]["actor.mlp.0.weight"])
    assert not torch.equal(data["average"]["actor.mlp.0.weight"], data["policy"]["actor.mlp.0.weight"])

    resumed, start, seen = _train_recording(cfg, tmp_path / "run", resume=True,
                                            total_samples=3 * cfg.samples_per_iteration)
    assert all(torch.equal(start[k], data["average"][k]) for k in start)
    final = load_checkpoint(tmp_path / "run" / "checkpoint.pt")["average"]
    assert all(torch.allclose(final[k], 0.5 * start[k] + 0.5 * seen[0][k], atol=1e-6) for k in start)

    warm = _smoke_cfg(1)  # a warm start takes the average, the weights that act
    warm.init_from = str(tmp_path / "run" / "checkpoint.pt")
    student = Trainer(warm, tmp_path / "warm", log_tensorboard=False)
    assert all(torch.equal(v, final[k]) for k, v in student.policy.state_dict().items())
    student.close()
    warm.refit_normalizer, warm.weight_average = True, 0.9  # a refit reparametrizes: the average restarts there
    refitted, _, seen = _train_recording(warm, tmp_path / "refit")
    assert seen == []
    assert all(torch.equal(v, refitted.average.state[k]) for k, v in refitted.policy.state_dict().items())
