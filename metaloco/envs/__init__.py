"""The vectorized locomotion environment: many robots in one batch, imitation reward, meta-episodes."""

from metaloco.envs.config import EnvConfig, RandomizationConfig
from metaloco.envs.locomotion import LocomotionEnv

__all__ = ["EnvConfig", "LocomotionEnv", "RandomizationConfig"]
