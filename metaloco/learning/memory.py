"""Memories of the policies: a GRU, a window of past observations, or none. All expose the same calls.

``step`` advances one time step for a batch; ``sequence`` replays stored sequences (T, N) from the
state saved at collection time, clearing the state where ``starts`` marks a new meta-episode. The GRU
replays every sequence in one ``nn.GRU`` call: sequences are cut at the marks into segments, padded to T
and run together (padding only follows the valid steps, and a GRU is causal, so it changes nothing).
"""

from __future__ import annotations

import torch
from torch import nn


class NoMemory(nn.Module):
    state_size = 0
    output_size = 0
    concat_obs = True

    def step(self, x: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return x[:, :0], state

    def sequence(self, x: torch.Tensor, state0: torch.Tensor, starts: torch.Tensor) -> torch.Tensor:
        return x[..., :0]


class GRUMemory(nn.Module):
    concat_obs = True

    def __init__(self, input_dim: int, hidden: int):
        super().__init__()
        self.gru = nn.GRU(input_dim, hidden)
        self.state_size = hidden
        self.output_size = hidden

    def step(self, x: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        y, h = self.gru(x[None], state[None].contiguous())
        return y[0], h[0]

    def sequence(self, x: torch.Tensor, state0: torch.Tensor, starts: torch.Tensor) -> torch.Tensor:
        T, N = starts.shape
        first = starts.clone()
        first[0] = True
        seg_in_col = torch.cumsum(first.long(), dim=0) - 1  # (T, N)
        per_col = seg_in_col[-1] + 1
        seg = seg_in_col + (torch.cumsum(per_col, 0) - per_col)[None, :]  # global segment id
        n_seg = int(per_col.sum())
        t_idx = torch.arange(T, device=x.device)[:, None].expand(T, N)
        seg_start = torch.zeros(n_seg, dtype=torch.long, device=x.device)
        seg_start[seg[first]] = t_idx[first]
        pos = t_idx - seg_start[seg]
        padded = x.new_zeros(T, n_seg, x.shape[-1])
        padded[pos, seg] = x
        h0 = x.new_zeros(n_seg, self.state_size)
        h0[seg[0]] = state0 * (~starts[0]).float()[:, None]
        out, _ = self.gru(padded, h0[None])
        return out[pos, seg]


class HistoryMemory(nn.Module):
    """The last ``length`` observations (the current one included), oldest first, zeros before a reset."""

    concat_obs = False

    def __init__(self, input_dim: int, length: int):
        super().__init__()
        self.dim = input_dim
        self.length = length
        self.state_size = input_dim * length
        self.output_size = input_dim * length

    def step(self, x: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        new = torch.cat((state[:, self.dim:], x), dim=-1)
        return new, new

    def sequence(self, x: torch.Tensor, state0: torch.Tensor, starts: torch.Tensor) -> torch.Tensor:
        T, N, D = x.shape
        L = self.length
        past = state0.reshape(N, L, D).transpose(0, 1) * (~starts[0]).float()[None, :, None]
        full = torch.cat((past, x), dim=0)  # (L + T, N, D); x_t sits at index L + t
        windows = full.unfold(0, L, 1)[1:]  # (T, N, D, L): window t covers x_{t-L+1} .. x_t
        t_idx = torch.arange(T, device=x.device)[:, None].expand(T, N)
        last_start = torch.cummax(torch.where(starts, t_idx, torch.full_like(t_idx, -L)), dim=0).values
        times = t_idx[..., None] - L + 1 + torch.arange(L, device=x.device)  # (T, N, L)
        keep = (times >= last_start[..., None]).float()
        return (windows.permute(0, 1, 3, 2) * keep[..., None]).reshape(T, N, L * D)
