"""Terrain geometry: one description of the ground that both plants build as real engine geometry.

A `Terrain` is a ground plane (possibly tilted or lowered), axis-aligned boxes on it (a step) and
an optional height grid (rough ground), all in the world frame (z up, the robot starting at the
origin). The plants turn these into engine geometry and use `drop_to_contact` to set the robot's
start on the local ground:

- flat (no terrain perturbation): the plane z = 0, exactly as before perturbations existed;
- slope: the plane through the origin with normal n = (-sin a cos d, -sin a sin d, cos a) (MuJoCo: a
  rotated plane geom; Drake: a posed HalfSpace), a = `degrees`, d = `direction`;
- step: the plane at the lower level and one box whose top is the upper level, its edge at
  x = position (MuJoCo and Drake: a box);
- rough: a height field h(x, y) = A f(x, y) / max|f| with f a sum of ROUGH_WAVES plane waves of
  wavelength L in random directions and phases (seeded by the perturbation's own seed), so the peak
  |h| over the grid is exactly A and the spatial spectrum sits at 1/L. MuJoCo samples it on a grid
  of L / MUJOCO_SAMPLES_PER_WAVELENGTH over MUJOCO_ROUGH_EXTENT as an hfield (linear between
  samples). Drake has no height field and treats meshes as their convex hull for point contact, so
  it gets a grid of boxes, one per sample of spacing L / DRAKE_SAMPLES_PER_WAVELENGTH over the
  smaller DRAKE_ROUGH_EXTENT (each box's top is its sample's height: a piecewise-constant field;
  Drake's geometry registration grows faster than linearly with the number of boxes, so the patch
  is a corridor along +x). Beyond either grid the ground is the plane at z = -A.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .perturbations import Rough, Slope, Step, Terrain as TerrainPerturbation

ROUGH_WAVES = 3
MUJOCO_SAMPLES_PER_WAVELENGTH = 8
MUJOCO_ROUGH_EXTENT = ((-2.0, 10.0), (-3.0, 3.0))   # m, world x and y ranges of the hfield
DRAKE_SAMPLES_PER_WAVELENGTH = 4
DRAKE_ROUGH_EXTENT = ((-0.6, 3.0), (-0.45, 0.45))   # m, world x and y ranges of the box grid
# Boxes reach this far below the lowest terrain point (solid ground, no thin shells to tunnel through).
BOX_DEPTH = 0.5  # m
# Half extent of the step's upper level in x and y (an "infinite" shelf).
STEP_HALF_EXTENT = 50.0  # m


@dataclass(frozen=True)
class GroundPlane:
    """The half space below the plane through `point` with unit `normal` (both world frame)."""

    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    point: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def drop_to_contact(self, centre: np.ndarray, radius: float) -> float:
        """How far (m) a sphere can move straight down before it touches the plane (negative when
        it penetrates): its normal distance over n_z, exact for a plane."""
        n = np.asarray(self.normal)
        return float((np.dot(np.asarray(centre) - np.asarray(self.point), n) - radius) / n[2])


@dataclass(frozen=True)
class GroundBox:
    """A solid axis-aligned box, world frame: centre and half sizes (m)."""

    name: str
    centre: tuple[float, float, float]
    half_size: tuple[float, float, float]

    @property
    def top(self) -> float:
        return self.centre[2] + self.half_size[2]

    def drop_to_contact(self, centre, radius: float) -> float:
        """How far (m) a sphere above the box can move straight down before it touches the box's
        top face or a top edge (inf if it passes beside the box)."""
        return drop_onto_rectangle(centre, radius, self.centre[:2], self.half_size[:2], self.top)


def drop_onto_rectangle(centre, radius: float, middle, half_size, top: float) -> float:
    """How far (m) a sphere can move straight down before it touches a horizontal rectangle (centre
    `middle`, half sizes `half_size`, height `top`, world frame): onto the face if its centre is
    over it, else onto the nearest edge point within `radius` horizontally; inf if none."""
    dx = max(abs(centre[0] - middle[0]) - half_size[0], 0.0)
    dy = max(abs(centre[1] - middle[1]) - half_size[1], 0.0)
    rho2 = dx * dx + dy * dy
    if rho2 >= radius * radius:
        return math.inf
    return float(centre[2] - top - math.sqrt(radius * radius - rho2))


@dataclass(frozen=True)
class HeightGrid:
    """Ground heights (m, world z) at x = x0 + j cell, y = y0 + i cell: heights[i, j] (row i along
    y, column j along x). `interpolation` says how the engine fills between samples: "linear"
    (MuJoCo's hfield) or "nearest" (Drake's boxes, one per sample, cell x cell wide)."""

    x0: float
    y0: float
    cell: float
    heights: np.ndarray
    interpolation: str

    @property
    def x_max(self) -> float:
        return self.x0 + (self.heights.shape[1] - 1) * self.cell

    @property
    def y_max(self) -> float:
        return self.y0 + (self.heights.shape[0] - 1) * self.cell

    def drop_to_contact(self, centre, radius: float) -> float:
        """How far (m) a sphere can move straight down before it touches the grid's surface: exact
        for "nearest" (box tops and edges of every cell within `radius`), the vertical gap under the
        centre for "linear" (off by at most radius (1 / cos(slope) - 1) on a sloped patch); inf
        outside the grid."""
        x, y, z = (float(c) for c in centre)
        if self.interpolation == "linear":
            h = self.height_at(x, y)
            return math.inf if h is None else z - radius - h
        nrow, ncol = self.heights.shape
        reach = int(math.ceil(radius / self.cell)) + 1
        j0, i0 = int(round((x - self.x0) / self.cell)), int(round((y - self.y0) / self.cell))
        drop, half = math.inf, (0.5 * self.cell, 0.5 * self.cell)
        for i in range(max(i0 - reach, 0), min(i0 + reach, nrow - 1) + 1):
            for j in range(max(j0 - reach, 0), min(j0 + reach, ncol - 1) + 1):
                middle = (self.x0 + j * self.cell, self.y0 + i * self.cell)
                drop = min(drop, drop_onto_rectangle(centre, radius, middle, half, float(self.heights[i, j])))
        return drop

    def height_at(self, x: float, y: float) -> float | None:
        """The grid's ground height under (x, y), None outside the grid."""
        u, v = (x - self.x0) / self.cell, (y - self.y0) / self.cell
        nrow, ncol = self.heights.shape
        if self.interpolation == "nearest":
            j, i = int(round(u)), int(round(v))
            return float(self.heights[i, j]) if 0 <= i < nrow and 0 <= j < ncol else None
        if not (0.0 <= u <= ncol - 1 and 0.0 <= v <= nrow - 1):
            return None
        j, i = min(int(u), ncol - 2), min(int(v), nrow - 2)
        fu, fv = u - j, v - i
        h = self.heights
        return float((1 - fv) * ((1 - fu) * h[i, j] + fu * h[i, j + 1]) + fv * ((1 - fu) * h[i + 1, j] + fu * h[i + 1, j + 1]))


@dataclass(frozen=True)
class Terrain:
    """The whole ground of one plant (world frame)."""

    plane: GroundPlane = GroundPlane()
    boxes: tuple[GroundBox, ...] = ()
    grid: HeightGrid | None = None

    def drop_to_contact(self, centre, radius: float) -> float:
        """How far (m) a sphere at `centre` can move straight down before it touches the ground
        (negative: it penetrates). Exact for the plane and for box tops (faces and edges); see
        HeightGrid.drop_to_contact for the grid."""
        drop = self.plane.drop_to_contact(np.asarray(centre, dtype=float), radius)
        for box in self.boxes:
            drop = min(drop, box.drop_to_contact(centre, radius))
        if self.grid is not None:
            drop = min(drop, self.grid.drop_to_contact(centre, radius))
        return drop


def flat() -> Terrain:
    return Terrain()


def slope_normal(slope: Slope) -> np.ndarray:
    """Unit normal (world) of a ground rising by slope.degrees along slope.direction (degrees)."""
    a, d = math.radians(slope.degrees), math.radians(slope.direction)
    return np.array([-math.sin(a) * math.cos(d), -math.sin(a) * math.sin(d), math.cos(a)])


def slope_terrain(slope: Slope) -> Terrain:
    return Terrain(plane=GroundPlane(normal=tuple(float(c) for c in slope_normal(slope))))


def step_terrain(step: Step) -> Terrain:
    """The lower level is the plane; the upper level a box from the edge on (a step up: x > position)
    or up to the edge (a step down: x < position, the robot starting on it)."""
    low, high = min(0.0, step.height), max(0.0, step.height)
    half_z = 0.5 * (high - (low - BOX_DEPTH))
    side = 1.0 if step.height > 0 else -1.0
    centre = (step.position + side * STEP_HALF_EXTENT, 0.0, high - half_z)
    box = GroundBox("step", centre, (STEP_HALF_EXTENT, STEP_HALF_EXTENT, half_z))
    return Terrain(plane=GroundPlane(point=(0.0, 0.0, low)), boxes=(box,))


def rough_waves(rough: Rough) -> tuple[np.ndarray, np.ndarray]:
    """(unit directions (ROUGH_WAVES, 2), phases (ROUGH_WAVES,)) of the rough field, from its seed."""
    rng = np.random.default_rng(rough.seed)
    angles = rng.uniform(0.0, np.pi, ROUGH_WAVES)
    phases = rng.uniform(0.0, 2 * np.pi, ROUGH_WAVES)
    return np.column_stack([np.cos(angles), np.sin(angles)]), phases


def rough_shape(rough: Rough, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """f(x, y): the unscaled field, a sum of unit plane waves of the rough's wavelength."""
    directions, phases = rough_waves(rough)
    k = 2 * np.pi / rough.wavelength
    return sum(np.cos(k * (dx * x + dy * y) + phase) for (dx, dy), phase in zip(directions, phases))


def rough_grid(rough: Rough, extent, samples_per_wavelength: int, interpolation: str) -> HeightGrid:
    """The field sampled on a grid over `extent` ((x_min, x_max), (y_min, y_max)), scaled so its
    peak |h| on that grid is rough.amplitude."""
    (x_lo, x_hi), (y_lo, y_hi) = extent
    cell = rough.wavelength / samples_per_wavelength
    xs = x_lo + cell * np.arange(int(math.floor((x_hi - x_lo) / cell)) + 1)
    ys = y_lo + cell * np.arange(int(math.floor((y_hi - y_lo) / cell)) + 1)
    X, Y = np.meshgrid(xs, ys)
    f = rough_shape(rough, X, Y)
    heights = rough.amplitude * f / np.max(np.abs(f))
    return HeightGrid(x0=float(xs[0]), y0=float(ys[0]), cell=cell, heights=heights, interpolation=interpolation)


def rough_terrain(rough: Rough, engine: str) -> Terrain:
    """The rough field as `engine` ("mujoco" or "drake") builds it (see the module doc)."""
    if engine == "mujoco":
        grid = rough_grid(rough, MUJOCO_ROUGH_EXTENT, MUJOCO_SAMPLES_PER_WAVELENGTH, "linear")
    elif engine == "drake":
        grid = rough_grid(rough, DRAKE_ROUGH_EXTENT, DRAKE_SAMPLES_PER_WAVELENGTH, "nearest")
    else:
        raise ValueError(f"no rough-terrain sampling for engine {engine!r}")
    return Terrain(plane=GroundPlane(point=(0.0, 0.0, -rough.amplitude)), grid=grid)


def terrain_for(perturbation: TerrainPerturbation | None, engine: str) -> Terrain:
    """The Terrain of a slope, step or rough perturbation (None: flat) as `engine` builds it."""
    if perturbation is None:
        return flat()
    if isinstance(perturbation, Slope):
        return slope_terrain(perturbation)
    if isinstance(perturbation, Step):
        return step_terrain(perturbation)
    if isinstance(perturbation, Rough):
        return rough_terrain(perturbation, engine)
    raise TypeError(f"not a terrain perturbation: {perturbation!r}")
