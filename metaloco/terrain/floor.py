"""A height-field floor in any robot's model, and the ground height under any point of it.

``with_field(spec, grid)`` turns the model contract's ``floor`` geom (a plane, in generated and imported robots
alike) into a height field over ``grid``; ``set_heights`` writes a scene into a compiled model. The floor stays
the one geom named ``floor``, so the contact sensors and the fall rule see every part of the ground as floor.

All field scenes share one elevation range (``FIELD_ELEVATION`` m, centred on z = 0), so models of one robot
with different scenes have the same structure and batch together, and MuJoCo's bounding boxes, fixed when a
model is compiled, stay valid whatever heights are written.

``HeightField`` reads any model's height-field floor (the field scenes' and domain randomization's) back into
metres, and ``ground_height`` interpolates it bilinearly, on numpy arrays and torch tensors alike.
"""

from __future__ import annotations

import mujoco
import numpy as np

from metaloco import MetalocoError
from metaloco.terrain.scenes import Grid

FIELD_ELEVATION = 10.0  # m from the lowest to the highest height a field scene can hold (-5 m to +5 m)
BASE_DEPTH = 0.1  # m of solid below the lowest point


def with_field(spec: mujoco.MjSpec, grid: Grid) -> mujoco.MjModel:
    """Compile ``spec`` with its ``floor`` geom replaced by a flat height field over ``grid`` (``set_heights``
    then draws the scene)."""
    try:
        floor = spec.geom("floor")
    except (KeyError, ValueError):
        floor = None
    if floor is None:
        raise MetalocoError("the robot model has no geom named 'floor' (import it first)")
    rows, cols = grid.shape
    field = spec.add_hfield(name="field", nrow=rows, ncol=cols,
                            size=[(grid.x1 - grid.x0) / 2, (grid.y1 - grid.y0) / 2, FIELD_ELEVATION, BASE_DEPTH])
    field.userdata = [0.0] * (rows * cols)  # MuJoCo normalizes these; set_heights writes the metres after compiling
    floor.type = mujoco.mjtGeom.mjGEOM_HFIELD
    floor.hfieldname = "field"
    floor.pos = [(grid.x0 + grid.x1) / 2, (grid.y0 + grid.y1) / 2, -FIELD_ELEVATION / 2]
    floor.quat = [1.0, 0.0, 0.0, 0.0]
    model = spec.compile()
    set_heights(model, np.zeros(grid.shape))
    return model


def set_heights(model: mujoco.MjModel, heights: np.ndarray) -> None:
    """Write ``heights`` (m, (rows, cols)) into the field floor of ``model`` (built by ``with_field``)."""
    shape = (int(model.hfield_nrow[0]), int(model.hfield_ncol[0]))
    if heights.shape != shape:
        raise MetalocoError(f"terrain of {heights.shape} samples for a height field of {shape}")
    if np.abs(heights).max(initial=0.0) > FIELD_ELEVATION / 2:
        raise MetalocoError(f"terrain heights beyond +-{FIELD_ELEVATION / 2:g} m")
    bottom = model.geom_pos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor"), 2]
    model.hfield_data[:] = ((heights - bottom) / model.hfield_size[0, 2]).ravel()


class HeightField:
    """The height-field floor of a compiled model, in metres: ``heights`` (rows, cols) on a grid starting at
    ``origin`` (x, y), ``cell`` (dx, dy) apart. A model without one has a flat floor at z = 0 (``flat``); ``uneven``:
    the heights have any relief (the fall rule lets a shin touch there)."""

    def __init__(self, model: mujoco.MjModel):
        floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self.flat = floor < 0 or model.geom_type[floor] != mujoco.mjtGeom.mjGEOM_HFIELD
        if self.flat:
            self.shape, self.heights = (1, 1), np.zeros((1, 1))
            self.origin, self.cell, self.bottom = np.zeros(2), np.ones(2), 0.0
            self.uneven = False
            return
        if not np.allclose(model.geom_quat[floor], (1, 0, 0, 0)):
            raise MetalocoError("a rotated height-field floor is not supported")
        hf = model.geom_dataid[floor]
        rows, cols = int(model.hfield_nrow[hf]), int(model.hfield_ncol[hf])
        sx, sy, sz, _ = model.hfield_size[hf]
        adr = model.hfield_adr[hf]
        pos = model.geom_pos[floor]
        self.shape = (rows, cols)
        self.bottom = float(pos[2])
        data = model.hfield_data[adr:adr + rows * cols].reshape(rows, cols).astype(np.float64)
        self.heights = self.bottom + sz * data
        self.uneven = bool(np.ptp(data) > 0)
        self.origin = np.array([pos[0] - sx, pos[1] - sy])
        self.cell = np.array([2 * sx / (cols - 1), 2 * sy / (rows - 1)])

    def height(self, x, y):
        """The ground height under points ``(x, y)`` (numpy arrays of any one shape)."""
        if self.flat:
            return np.zeros_like(np.asarray(x, dtype=np.float64))
        return ground_height(self.heights[None], self.origin[None], self.cell[None], np.asarray(x)[None],
                             np.asarray(y)[None])[0]


def ground_height(heights, origin, cell, x, y, maps=None):
    """Bilinear ground height of height maps ``heights`` (M, rows, cols) at points ``x``, ``y`` (B, ...): point row
    b on map ``maps[b]`` (default: map b, with B = M). The maps start at ``origin`` (M, 2) and are sampled ``cell``
    (M, 2) apart; points beyond a map take its edge. Works on numpy arrays and torch tensors alike (one expression
    for the env's batch and a single robot)."""
    rows, cols = heights.shape[-2:]
    extra = (1,) * (x.ndim - 1)
    if maps is None:
        maps = _arange_like(x)
    origin, cell = origin[maps], cell[maps]
    u = (x - origin[:, 0].reshape(-1, *extra)) / cell[:, 0].reshape(-1, *extra)
    v = (y - origin[:, 1].reshape(-1, *extra)) / cell[:, 1].reshape(-1, *extra)
    u, v = u.clip(0, cols - 1), v.clip(0, rows - 1)
    c0, r0 = (u // 1).clip(0, cols - 2), (v // 1).clip(0, rows - 2)
    fu, fv = u - c0, v - r0
    c0, r0 = _index(c0), _index(r0)
    b = _index(0 * c0 + maps.reshape(-1, *extra))
    h00, h01 = heights[b, r0, c0], heights[b, r0, c0 + 1]
    h10, h11 = heights[b, r0 + 1, c0], heights[b, r0 + 1, c0 + 1]
    return (1 - fv) * ((1 - fu) * h00 + fu * h01) + fv * ((1 - fu) * h10 + fu * h11)


def _index(x):
    return x.long() if hasattr(x, "long") else x.astype(np.int64)


def _arange_like(x):
    """0..B-1 for the batch dimension of ``x``, as numpy or torch like ``x``."""
    if hasattr(x, "long"):
        import torch

        return torch.arange(x.shape[0], device=x.device)
    return np.arange(x.shape[0])
