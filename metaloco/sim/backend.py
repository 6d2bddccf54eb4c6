"""Batched physics behind a small interface, so a GPU backend (MuJoCo Warp) can replace the CPU one.

The CPU backend steps every environment, each with its own MjModel, in compiled code on a persistent
thread pool (``mujoco.rollout``): one call per policy step, no Python loop over environments.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np
from mujoco import rollout


@dataclass
class StepOutput:
    qpos: np.ndarray  # (B, nq) after the last physics step
    qvel: np.ndarray  # (B, nv)
    sensordata: np.ndarray  # (B, nsub, nsensordata), every physics step


class PhysicsBackend(Protocol):
    num_envs: int
    nq: int
    nv: int

    def set_models(self, env_ids: np.ndarray, models: list[mujoco.MjModel]) -> None: ...

    def model(self, env_id: int) -> mujoco.MjModel: ...

    def set_state(self, env_ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None: ...

    def step(self, control: np.ndarray) -> StepOutput: ...


class MujocoCpuBackend:
    """``mujoco.rollout`` over one MjModel per environment; ``control`` is (B, nsub, nu) position targets."""

    def __init__(self, models: list[mujoco.MjModel], nthread: int | None = None):
        self.num_envs = len(models)
        self.models = list(models)
        m0 = models[0]
        self.nq, self.nv, self.nu = m0.nq, m0.nv, m0.nu
        self.nthread = max(1, min(nthread or os.cpu_count() or 1, self.num_envs))
        self._pool = rollout.Rollout(nthread=self.nthread)
        self._datas = [mujoco.MjData(m0) for _ in range(self.nthread)]
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nstate = mujoco.mj_stateSize(m0, spec)
        # Offsets of qpos and qvel inside the full-physics state vector (time comes first).
        self._qpos = slice(1, 1 + self.nq)
        self._qvel = slice(1 + self.nq, 1 + self.nq + self.nv)
        self.state = np.zeros((self.num_envs, self.nstate))
        data = mujoco.MjData(m0)
        mujoco.mj_getState(m0, data, self.state[0], spec)
        self.state[:] = self.state[0]
        self._out_state: np.ndarray | None = None
        self._out_sensor: np.ndarray | None = None

    def close(self) -> None:
        self._pool.close()

    def model(self, env_id: int) -> mujoco.MjModel:
        return self.models[env_id]

    def set_models(self, env_ids: np.ndarray, models: list[mujoco.MjModel]) -> None:
        for i, m in zip(env_ids, models):
            self.models[int(i)] = m

    def set_state(self, env_ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        self.state[env_ids, 0] = 0.0
        self.state[env_ids, self._qpos] = qpos
        self.state[env_ids, self._qvel] = qvel
        self.state[env_ids, self._qvel.stop:] = 0.0

    @property
    def qpos(self) -> np.ndarray:
        return self.state[:, self._qpos]

    @property
    def qvel(self) -> np.ndarray:
        return self.state[:, self._qvel]

    def step(self, control: np.ndarray) -> StepOutput:
        nsub = control.shape[1]
        nsensor = self.models[0].nsensordata
        if self._out_state is None or self._out_state.shape[1] != nsub:
            self._out_state = np.empty((self.num_envs, nsub, self.nstate))
            self._out_sensor = np.empty((self.num_envs, nsub, nsensor))
        self._pool.rollout(
            self.models, self._datas, self.state, np.ascontiguousarray(control, dtype=np.float64),
            nstep=nsub, control_spec=mujoco.mjtState.mjSTATE_CTRL.value,
            state=self._out_state, sensordata=self._out_sensor, skip_checks=True,
        )
        self.state[:] = self._out_state[:, -1]
        return StepOutput(self.qpos.copy(), self.qvel.copy(), self._out_sensor)
