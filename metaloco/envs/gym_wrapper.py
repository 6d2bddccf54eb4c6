"""A gymnasium.Env for one robot, on top of the batched environment (batch of one)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch

from metaloco.envs.config import ACTION_DIM, EnvConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.robots.spec import RobotSpec, load_template


class LocomotionGymEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, robot: RobotSpec | None = None, cfg: EnvConfig | None = None):
        self.robot = robot or load_template("go1")
        self.base_cfg = cfg or EnvConfig()
        # the environment's observation: the policy's, then the critic's privileged inputs where configured
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.base_cfg.critic_obs_dim,), np.float32)
        limit = self.base_cfg.action_clip
        self.action_space = gym.spaces.Box(-limit, limit, (ACTION_DIM,), np.float32)
        self._env: LocomotionEnv | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if self._env is None or seed is not None:
            if self._env is not None:
                self._env.close()
            cfg = EnvConfig(**{**self.base_cfg.__dict__, "num_envs": 1, "threads": 1,
                               "seed": seed if seed is not None else self.base_cfg.seed})
            self._env = LocomotionEnv([self.robot], cfg, robot_assignment=[0])
            obs = self._env.reset()
        else:
            self._env.restart_episodes(torch.zeros(1, dtype=torch.long))
            obs = self._env.observe()
        return obs[0].numpy().astype(np.float32), {}

    def step(self, action):
        obs, reward, done, info = self._env.step(torch.as_tensor(np.asarray(action, dtype=np.float32))[None])
        terminated = bool(info["fell"][0])
        truncated = bool(info["timeout"][0])
        out = info["terminal_obs"] if (terminated or truncated) else obs
        return (out[0].numpy().astype(np.float32), float(reward[0]), terminated, truncated,
                {"terms": {k: float(v[0]) for k, v in info["terms"].items()}})

    def close(self):
        if self._env is not None:
            self._env.close()
            self._env = None
