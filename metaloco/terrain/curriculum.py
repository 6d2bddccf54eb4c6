"""The terrain curriculum of training: every environment slot has a terrain kind and a level, and moves a level up
or down after each episode by how far its robot got against its command.

The rule (``next_levels``, legged_gym's in spirit, for short episodes): up one level when the episode timed out
(no fall) and the base covered at least ``up_fraction`` of the distance its reference covered (the displacement
projected on the reference's); down one when the robot fell or covered less than ``down_fraction``; else it
stays. Levels are a ladder per kind (``TerrainConfig.height_levels`` and ``slope_levels``; by default the field
test's, ``scenes.levels``) up to the field's hardest row; a slot that climbs to the top stays there while it
succeeds. The logs give each kind's mean level as an index and as a value (h0 fraction or degrees), the value
comparing runs on different ladders.

Slots take the kinds in turn (slot i: ``kinds[i % len(kinds)]``) and keep theirs for the whole run; ``flat`` is a
kind of its own (one level), so flat-ground walking keeps its share. A slot keeps its terrain kind across robots
and meta-episodes; its level, and the scene drawn at that level for its robot's height, change between
episodes, so the recurrent state meets a new ground at every episode start as it meets a new robot every K.
A checkpoint keeps every slot's level (``LocomotionEnv.curricula_state``) and a resumed run goes on at them (not under
torchrun: the ranks' levels differ, and a resume starts them again). Without it, terrain v7's resume at 4.03 M samples
(``docs/results/terrain/gru_laptop_terrain_v7/metrics.jsonl.gz``) started every slot at level 0 again and took 0.36-1.28
M samples, by kind, to climb back to 95% of its mean levels.
"""

from __future__ import annotations

import torch

from metaloco.terrain.scenes import HEIGHT_LEVELS, SLOPE_LEVELS, Terrain, levels


def next_levels(level: torch.Tensor, top: torch.Tensor, fell: torch.Tensor, progress: torch.Tensor,
                up_fraction: float, down_fraction: float) -> torch.Tensor:
    """The slots' levels after their episodes: ``level`` and ``top`` (k,) level indices, ``fell`` (k,) bool,
    ``progress`` (k,) the distance covered over the reference's (module docstring)."""
    up = ~fell & (progress >= up_fraction)
    down = fell | (progress < down_fraction)
    return torch.minimum(torch.clamp(level + up.long() - down.long(), min=0), top)


def progress_along(actual: torch.Tensor, reference: torch.Tensor) -> torch.Tensor:
    """How far the base got (B, 2) along the reference's displacement (B, 2), as a fraction of it."""
    length = (reference * reference).sum(-1).clamp(min=1e-6)
    return (actual * reference).sum(-1) / length


class TerrainCurriculum:
    """Each slot's kind and level (module docstring)."""

    def __init__(self, kinds: tuple[str, ...], num_slots: int, start_level: int, device: torch.device,
                 height_levels: tuple[float, ...] = HEIGHT_LEVELS, slope_levels: tuple[float, ...] = SLOPE_LEVELS):
        self.kinds = kinds
        self.levels = [levels(k, height_levels, slope_levels) for k in kinds]
        self.kind = torch.arange(num_slots, device=device) % len(kinds)
        self.top = torch.tensor([len(lv) - 1 for lv in self.levels], device=device)[self.kind]
        self.level = torch.minimum(torch.full((num_slots,), start_level, device=device), self.top)

    def terrain(self, slot: int) -> Terrain:
        kind = int(self.kind[slot])
        return Terrain(self.kinds[kind], self.levels[kind][int(self.level[slot])])

    def on_flat(self, ids: torch.Tensor) -> torch.Tensor:
        """Which slots of ``ids`` are on the flat kind."""
        flat = [i for i, k in enumerate(self.kinds) if k == "flat"]
        return torch.isin(self.kind[ids], torch.tensor(flat, device=self.kind.device))

    def update(self, ids: torch.Tensor, fell: torch.Tensor, progress: torch.Tensor, up_fraction: float,
               down_fraction: float) -> torch.Tensor:
        """Move slots ``ids`` after their episodes; returns those whose level changed."""
        new = next_levels(self.level[ids], self.top[ids], fell, progress, up_fraction, down_fraction)
        changed = ids[new != self.level[ids]]
        self.level[ids] = new
        return changed

    def stats(self) -> dict[str, float]:
        """For the logs: the mean level per kind (its index and its value), and the share of slots at each level
        index."""
        out = {}
        for k, kind in enumerate(self.kinds):
            mine = self.level[self.kind == k]
            if kind == "flat" or len(mine) == 0:
                continue
            out[f"terrain/{kind}/mean_level"] = float(mine.float().mean())
            out[f"terrain/{kind}/mean_level_value"] = float(torch.tensor(self.levels[k])[mine.cpu()].mean())
        for lv in range(int(self.top.max()) + 1):
            out[f"terrain/share_level_{lv}"] = float((self.level == lv).float().mean())
        return out
