"""Uneven terrain: a MuJoCo height field that replaces the flat floor (domain randomization).

The grid is fixed at model-build time (``HALF_SIZE`` m each way from the origin, ``CELLS`` samples a side);
each environment slot then gets its own random heights written into its model's ``hfield_data``. Heights
are stored in [0, 1] and scaled by the field's elevation ``height`` (peak to peak); the floor geom sits at
``-height / 2``, so a stored 0.5 is the flat floor ``z = 0`` of the plane it replaces.

Every episode starts at the origin from the reference stance, so a disc of ``FLAT_RADIUS`` around it is kept
flat (a foot placed inside a bump would be pushed out violently); the bumps ramp in over ``RAMP`` m.
"""

from __future__ import annotations

import numpy as np

HALF_SIZE = 6.0  # m: the field covers [-6, 6] m in x and y; 128 steps at 1 m/s travel 2.56 m
CELLS = 121  # samples a side: 10 cm between samples
BASE_DEPTH = 0.1  # m of solid below the lowest point (MuJoCo's height-field base)
FLAT_RADIUS = 0.5  # m around the origin kept flat
RAMP = 0.5  # m over which the bumps fade in
BUMP_SPACING = 0.4  # m between the random control points that the field interpolates


def hfield_xml(height: float) -> tuple[str, str]:
    """The ``<hfield>`` asset of elevation ``height`` (m) and the shape attributes of the floor geom on it."""
    asset = (f'    <hfield name="terrain" nrow="{CELLS}" ncol="{CELLS}" '
             f'size="{HALF_SIZE:g} {HALF_SIZE:g} {height:.6g} {BASE_DEPTH:g}"/>\n')
    shape = f'type="hfield" hfield="terrain" pos="0 0 {-height / 2:.6g}"'
    return asset, shape


def grid_coordinates() -> np.ndarray:
    """The x (and y) coordinate of every sample along a side of the grid (m)."""
    return np.linspace(-HALF_SIZE, HALF_SIZE, CELLS)


def random_heights(rng: np.random.Generator) -> np.ndarray:
    """(CELLS, CELLS) heights in [0, 1], row = y and column = x as MuJoCo stores them: uniform random control
    points every ``BUMP_SPACING`` m, bilinearly interpolated, flat (0.5) near the origin."""
    coarse_n = int(round(2 * HALF_SIZE / BUMP_SPACING)) + 1
    coarse = rng.uniform(0.0, 1.0, size=(coarse_n, coarse_n))
    coarse_xy = np.linspace(-HALF_SIZE, HALF_SIZE, coarse_n)
    xy = grid_coordinates()
    rows = np.stack([np.interp(xy, coarse_xy, row) for row in coarse])  # interpolate along x
    field = np.stack([np.interp(xy, coarse_xy, col) for col in rows.T], axis=1)  # then along y
    radius = np.hypot(*np.meshgrid(xy, xy))
    blend = np.clip((radius - FLAT_RADIUS) / RAMP, 0.0, 1.0)
    return 0.5 + blend * (field - 0.5)
