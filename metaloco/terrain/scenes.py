"""The field scenes: flat ground, slopes, stairs, rough ground and boxes, as pure functions of a level and a robot.

A scene is a height map on a ``Grid`` (x forward, the robot starting at the origin facing +x). The ground within
``START`` m ahead of the origin (and everywhere behind it) is the flat floor ``z = 0``, so every robot starts from
its reference stance on flat ground; the scene's feature begins ``START`` m ahead and runs to the end of the grid.
``both_ways`` mirrors it behind the origin (training, whose commands walk backward too: stairs up then climb both
ways, from a flat landing in the middle).

Levels: a step, box or bump height is a fraction of the robot's nominal base height ``h0`` (``HEIGHT_LEVELS``:
0.05-0.5 h0, about 1.7-17 cm for Go1's 0.33 m), a slope is in degrees (``SLOPE_LEVELS``). By kind:

- ``slope_up`` / ``slope_down``: a ramp at the level's angle, rising (falling) linearly from ``START``;
- ``stairs_up`` / ``stairs_down``: steps of the level's height and ``TREAD`` m, the first edge at ``START``,
  ``STAIR_STEPS`` of them, then a landing;
- ``rough``: random heights in ``[0, H]`` at control points every ``ROUGH_SPACING`` m, interpolated bilinearly
  (legged_gym's random-uniform terrain is 0.2 m between its points too), faded in over the first spacing;
- ``boxes``: a grid of ``BOX_SIZE`` m squares, each raised by exactly ``H`` with probability ``BOX_FILL``;
- ``flat``: no feature (the plane floor of every other protocol).

Random kinds draw from the generator they are given, so an episode's layout is reproducible from its seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from metaloco import MetalocoError

START = 0.5  # m ahead of the origin where the feature begins
TREAD = 0.3  # m: the stairs' tread (legged_gym's are 0.31 m)
STAIR_STEPS = 15  # then a landing; 15 x 0.3 m covers the field protocol's 4 m walk
ROUGH_SPACING = 0.2  # m between rough ground's random control points
BOX_SIZE = 0.3  # m, the side of a box
BOX_FILL = 0.5  # probability that a box is raised
HEIGHT_LEVELS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5)  # fractions of the nominal base height h0
SLOPE_LEVELS = (5.0, 10.0, 15.0, 20.0, 25.0)  # degrees
FINE_HEIGHT_LEVELS = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5)
"""A finer ladder for the terrain curriculum (``TerrainConfig.height_levels``): 10 levels, legged_gym's count, so no
step between levels doubles the height. Measured against the field's ladder in the ``laptop_terrain`` preset's
notes (it did worse there); kept for runs that ask for it."""
KINDS = ("flat", "slope_up", "slope_down", "stairs_up", "stairs_down", "rough", "boxes")
SLOPE_KINDS = ("slope_up", "slope_down")
RANDOM_KINDS = ("rough", "boxes")


@dataclass(frozen=True)
class Grid:
    """A rectangle of height samples: x in [x0, x1], y in [y0, y1], ``cell`` m apart (both ends included)."""

    x0: float
    x1: float
    y0: float
    y1: float
    cell: float

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols): rows along y, columns along x, as MuJoCo stores a height field."""
        return (round((self.y1 - self.y0) / self.cell) + 1, round((self.x1 - self.x0) / self.cell) + 1)

    def coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """The x of every column and the y of every row."""
        rows, cols = self.shape
        return np.linspace(self.x0, self.x1, cols), np.linspace(self.y0, self.y1, rows)


FIELD_GRID = Grid(-1.5, 6.5, -2.0, 2.0, 0.025)
"""The field protocol's scene: 8 x 4 m at 2.5 cm, room for a 4 m walk from the origin and its drift sideways."""


def train_grid(half_x: float, half_y: float) -> Grid:
    """A training episode's scene (``both_ways``), ``half_x`` m each way along x and ``half_y`` along y from the start,
    at the field's resolution."""
    return Grid(-half_x, half_x, -half_y, half_y, FIELD_GRID.cell)


TRAIN_GRID = train_grid(3.5, 2.0)
"""The default training scene: 2.56 s at up to 1 m/s either way, turning (``TerrainConfig.half_size``)."""


@dataclass(frozen=True)
class Terrain:
    """A kind and a level (a fraction of h0, or degrees for slopes; 0 for flat)."""

    kind: str
    level: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise MetalocoError(f"unknown terrain '{self.kind}'; known: {', '.join(KINDS)}")
        if self.kind == "flat":
            if self.level != 0:
                raise MetalocoError("flat terrain has no level")
        elif self.kind in SLOPE_KINDS:
            if not 0 < self.level <= 40:
                raise MetalocoError(f"a slope's level is its angle in degrees, in (0, 40]; got {self.level:g}")
        elif not 0 < self.level <= 1:
            raise MetalocoError(f"a {self.kind} level is a fraction of the robot's height h0, in (0, 1]; "
                                f"got {self.level:g}")

    @property
    def name(self) -> str:
        return self.kind if self.kind == "flat" else f"{self.kind}/{self.level:g}"

    def feature_height(self, h0: float) -> float:
        """The step, box or bump height (m) of this level for a robot of nominal height ``h0``; 0 for slopes."""
        return 0.0 if self.kind in ("flat", *SLOPE_KINDS) else self.level * h0

    def heights(self, h0: float, grid: Grid = FIELD_GRID, rng: np.random.Generator | None = None,
                both_ways: bool = False, start: float = START) -> np.ndarray:
        """The ground height (m) at every grid sample, (rows, cols); ``rng`` draws the random kinds' layout; the
        feature begins ``start`` m ahead (and behind, ``both_ways``)."""
        x, y = grid.coordinates()
        if both_ways:
            x = np.abs(x)
        ahead = np.maximum(x - start, 0.0)  # distance into the feature, 0 before it
        h = self.feature_height(h0)
        if self.kind == "flat":
            profile = np.zeros_like(x)
        elif self.kind in SLOPE_KINDS:
            profile = math.tan(math.radians(self.level)) * ahead
        elif self.kind in ("stairs_up", "stairs_down"):
            profile = h * np.minimum(np.floor(ahead / TREAD) + 1, STAIR_STEPS) * (x >= start)
        else:
            return self._random_heights(h, x, y, grid, rng or np.random.default_rng(0), start)
        if self.kind.endswith("_down"):
            profile = -profile
        return np.broadcast_to(profile, grid.shape).copy()

    def _random_heights(self, h: float, x: np.ndarray, y: np.ndarray, grid: Grid,
                        rng: np.random.Generator, start: float) -> np.ndarray:
        """``x``: the grid's columns, or their distance from the origin (both ways)."""
        if self.kind == "boxes":
            col = np.floor((x - start) / BOX_SIZE).astype(int)
            row = np.floor((y - grid.y0) / BOX_SIZE).astype(int)
            raised = rng.random((row.max() + 1, col.max() + 1)) < BOX_FILL
            field = h * raised[row][:, np.maximum(col, 0)]
            return field * (x >= start)
        xs = np.arange(start, x.max() + ROUGH_SPACING, ROUGH_SPACING)
        ys = np.arange(grid.y0, grid.y1 + ROUGH_SPACING, ROUGH_SPACING)
        coarse = rng.uniform(0.0, h, size=(len(ys), len(xs)))
        along_x = np.stack([np.interp(x, xs, row) for row in coarse])  # (len(ys), cols)
        field = np.stack([np.interp(y, ys, column) for column in along_x.T], axis=1)  # (rows, cols)
        return field * np.clip((x - start) / ROUGH_SPACING, 0.0, 1.0)


def levels(kind: str, height_levels: tuple[float, ...] = HEIGHT_LEVELS,
           slope_levels: tuple[float, ...] = SLOPE_LEVELS) -> tuple[float, ...]:
    """The levels of ``kind``: by default those the field protocol runs."""
    if kind == "flat":
        return (0.0,)
    return slope_levels if kind in SLOPE_KINDS else height_levels


def field_terrains() -> list[Terrain]:
    """Every kind at every level, flat first."""
    return [Terrain(kind, level) for kind in KINDS for level in levels(kind)]


def parse_terrain(text: str) -> Terrain:
    """``KIND`` or ``KIND:LEVEL`` (``stairs_up:0.2``: steps of 0.2 h0; ``slope_down:15``: 15 degrees)."""
    kind, _, level = text.strip().partition(":")
    if kind != "flat" and not level:
        raise MetalocoError(f"terrain '{text}' needs a level (KIND:LEVEL, e.g. stairs_up:0.2 or slope_up:10)")
    try:
        value = float(level) if level else 0.0
    except ValueError:
        raise MetalocoError(f"terrain '{text}': the level must be a number") from None
    return Terrain(kind, value)
