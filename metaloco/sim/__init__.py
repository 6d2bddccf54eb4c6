"""Physics backends: advance a batch of MuJoCo models (one per environment) a few physics steps at a time."""

from metaloco.sim.backend import MujocoCpuBackend, PhysicsBackend, StepOutput

__all__ = ["MujocoCpuBackend", "PhysicsBackend", "StepOutput"]
