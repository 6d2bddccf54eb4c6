"""Data-parallel training with ``torch.distributed``, as launched by ``torchrun``.

Every rank owns its environments and a share of the training robots (a contiguous block of them) and
collects its own rollouts; the PPO update averages gradients over ranks after each minibatch (so the
optimizer steps are identical and the weights stay equal), normalizes advantages with global statistics,
and the observation normalizer is updated with statistics reduced over ranks. Rank 0 alone writes the run
folder. A single process is the world of one, where every reduction is the identity.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from datetime import timedelta

import torch
import torch.distributed as dist

from metaloco import MetalocoError

PEER_TIMEOUT = timedelta(minutes=5)  # a rank that stops answering stops the others after this


class PeerLostError(RuntimeError):
    """A collective failed: another rank died or stopped answering. The backends say so in several ways (gloo a
    plain RuntimeError "Connection closed by peer", a timeout a DistBackendError), all of them this one."""


def _collective(operation, *args, **kwargs) -> None:
    try:
        operation(*args, **kwargs)
    except RuntimeError as err:
        lines = str(err).strip().splitlines()
        # the first line, without gloo's "[.../pair.cc:553] " source location
        raise PeerLostError(re.sub(r"^\[[^\]]*\]\s*", "", lines[0]) if lines else type(err).__name__) from err


@dataclass(frozen=True)
class World:
    rank: int = 0
    size: int = 1

    @property
    def main(self) -> bool:
        return self.rank == 0

    @property
    def distributed(self) -> bool:
        return self.size > 1

    def all_sum(self, tensor: torch.Tensor) -> torch.Tensor:
        """The elementwise sum over ranks (in place, and returned)."""
        if self.distributed:
            _collective(dist.all_reduce, tensor, op=dist.ReduceOp.SUM)
        return tensor

    def average_gradients(self, parameters) -> None:
        """Replace every gradient by its mean over ranks, in one flat reduction."""
        if not self.distributed:
            return
        grads = [p.grad for p in parameters if p.grad is not None]
        flat = torch.cat([g.reshape(-1) for g in grads])
        self.all_sum(flat).div_(self.size)
        offset = 0
        for g in grads:
            g.copy_(flat[offset:offset + g.numel()].view_as(g))
            offset += g.numel()

    def broadcast_module(self, module: torch.nn.Module) -> None:
        """Rank 0's parameters and buffers everywhere."""
        if self.distributed:
            for tensor in list(module.parameters()) + list(module.buffers()):
                _collective(dist.broadcast, tensor.data, src=0)


def mean_and_var(x: torch.Tensor, world: World) -> tuple[torch.Tensor, torch.Tensor, int]:
    """Mean and biased variance over dimension 0 of ``x`` (N, ...) pooled over ranks, and the pooled count.
    A world of one takes torch's own two-pass statistics, so a single process computes what it always did."""
    if not world.distributed:
        return x.mean(0), x.var(0, unbiased=False), x.shape[0]
    # sums of squares in float64: the one-pass variance stays exact; a rank may hold no rows (x.shape[0] == 0)
    flat = x.reshape(x.shape[0], math.prod(x.shape[1:])).double()
    count = torch.tensor([float(x.shape[0])], device=x.device, dtype=torch.float64)
    sums = world.all_sum(torch.cat([flat.sum(0), (flat * flat).sum(0), count]))
    n, dim = sums[-1], flat.shape[1]
    mean = sums[:dim] / n
    var = (sums[dim:2 * dim] / n - mean**2).clamp_min(0.0)
    shape = x.shape[1:]
    return mean.to(x.dtype).reshape(shape), var.to(x.dtype).reshape(shape), int(n.item())


def init_world(device: torch.device) -> tuple[World, torch.device]:
    """The world torchrun describes in the environment (``WORLD_SIZE``, ``RANK``), its process group joined, and
    this rank's device (``cuda`` becomes the rank's own GPU, ``cuda:LOCAL_RANK``); a world of one without torchrun."""
    size = int(os.environ.get("WORLD_SIZE", "1"))
    if size <= 1:
        return World(), device
    if device.type == "cuda" and device.index is None:
        device = torch.device("cuda", int(os.environ.get("LOCAL_RANK", "0")))
    if not dist.is_initialized():
        if "MASTER_ADDR" not in os.environ:
            raise MetalocoError("WORLD_SIZE is set but MASTER_ADDR is not: launch distributed runs with torchrun")
        if device.type == "cuda":
            torch.cuda.set_device(device)
        dist.init_process_group("nccl" if device.type == "cuda" else "gloo", rank=int(os.environ.get("RANK", "0")),
                                world_size=size, timeout=PEER_TIMEOUT)
    return World(rank=dist.get_rank(), size=dist.get_world_size()), device


def close_world(world: World, peers_alive: bool = True) -> None:
    """Leave the process group together: a rank that destroys its group while a peer still holds the connection
    (rank 0 writing the last checkpoint) can abort in gloo's teardown ("terminate called without an active
    exception"), so every rank first waits for the others, unless a peer is already gone."""
    if world.distributed and dist.is_initialized():
        if peers_alive:
            _collective(dist.barrier)
        dist.destroy_process_group()
