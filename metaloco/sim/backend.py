"""Batched physics behind a small interface, so a GPU backend (MuJoCo Warp) can replace the CPU one.

The CPU backend steps every environment, each with its own MjModel, in compiled code on a persistent
thread pool (``mujoco.rollout``): one call per policy step, no Python loop over environments. The MuJoCo Warp
backend (``metaloco.sim.warp_backend``, an optional extra) steps them as the worlds of one model.

Backends take numpy arrays or torch tensors (the environment hands over its tensors as they are) and return
arrays ``torch.as_tensor`` takes: numpy from the CPU backend, torch tensors on its device from Warp's.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np
import torch
from mujoco import rollout

from metaloco import MetalocoError

BACKENDS = ("cpu", "warp")

Array = np.ndarray | torch.Tensor


@dataclass
class StepOutput:
    qpos: Array  # (B, nq) after the last physics step
    qvel: Array  # (B, nv)
    sensordata: Array  # (B, nsub, nsensordata), every physics step


class PhysicsBackend(Protocol):
    num_envs: int
    nq: int
    nv: int

    def set_models(self, env_ids: Array, models: list[mujoco.MjModel]) -> None: ...

    def model(self, env_id: int) -> mujoco.MjModel: ...

    def set_state(self, env_ids: Array, qpos: Array, qvel: Array) -> None: ...

    def step(self, control: Array) -> StepOutput: ...


def make_backend(kind: str, models: list[mujoco.MjModel], threads: int | None = None,
                 device: str | torch.device = "cpu") -> PhysicsBackend:
    """The backend ``kind`` over ``models``: ``cpu`` (``mujoco.rollout`` on ``threads`` threads) or ``warp``
    (MuJoCo Warp on ``device``)."""
    if kind == "cpu":
        return MujocoCpuBackend(models, threads)
    if kind == "warp":
        from metaloco.sim.warp_backend import MujocoWarpBackend  # MuJoCo Warp is an optional extra

        return MujocoWarpBackend(models, device)
    raise MetalocoError(f"unknown physics backend '{kind}'; known: {', '.join(BACKENDS)}")


def _host(x: Array) -> np.ndarray:
    """``x`` (numpy or a torch tensor on any device) as a numpy array."""
    return x.detach().cpu().numpy() if isinstance(x, torch.Tensor) else np.asarray(x)


_SIZES = ("nq", "nv", "nu", "na", "nbody", "njnt", "ngeom", "nsite", "nsensor", "nsensordata", "nhfield",
          "nhfielddata", "ntendon", "neq", "nmocap", "nkey")


def model_structure(model: mujoco.MjModel) -> tuple[int, ...]:
    """The sizes an MjData is allocated by: models that share them can share the thread pool's MjData."""
    return tuple(int(getattr(model, name)) for name in _SIZES)


class MujocoCpuBackend:
    """``mujoco.rollout`` over one MjModel per environment; ``control`` is (B, nsub, nu) position targets.

    Every model must have the same structure (``model_structure``): the pool's MjData are allocated from the
    first one. Generated robots always do; imported robots usually differ, and are batched apart."""

    def __init__(self, models: list[mujoco.MjModel], nthread: int | None = None):
        self.num_envs = len(models)
        self.models = list(models)
        m0 = models[0]
        self.structure = model_structure(m0)
        self._check(models)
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

    def set_models(self, env_ids: Array, models: list[mujoco.MjModel]) -> None:
        self._check(models)
        for i, m in zip(env_ids, models):
            self.models[int(i)] = m

    def _check(self, models: list[mujoco.MjModel]) -> None:
        if any(model_structure(m) != self.structure for m in models):
            raise MetalocoError("the CPU backend steps models of one structure together (same bodies, joints, geoms, "
                                "sites and sensors); batch robots of different structures apart")

    def set_state(self, env_ids: Array, qpos: Array, qvel: Array) -> None:
        env_ids = _host(env_ids)
        self.state[env_ids, 0] = 0.0
        self.state[env_ids, self._qpos] = _host(qpos)
        self.state[env_ids, self._qvel] = _host(qvel)
        self.state[env_ids, self._qvel.stop:] = 0.0

    @property
    def qpos(self) -> np.ndarray:
        return self.state[:, self._qpos]

    @property
    def qvel(self) -> np.ndarray:
        return self.state[:, self._qvel]

    def step(self, control: Array) -> StepOutput:
        nsub = control.shape[1]
        nsensor = self.models[0].nsensordata
        if self._out_state is None or self._out_state.shape[1] != nsub:
            self._out_state = np.empty((self.num_envs, nsub, self.nstate))
            self._out_sensor = np.empty((self.num_envs, nsub, nsensor))
        self._pool.rollout(
            self.models, self._datas, self.state, np.ascontiguousarray(_host(control), dtype=np.float64),
            nstep=nsub, control_spec=mujoco.mjtState.mjSTATE_CTRL.value,
            state=self._out_state, sensordata=self._out_sensor, skip_checks=True,
        )
        self.state[:] = self._out_state[:, -1]
        return StepOutput(self.qpos.copy(), self.qvel.copy(), self._out_sensor)
