"""Path planning for the base: an occupancy grid of the map's static bodies (their boxes, as rotated,
grown by the robot's radius) and A* on it, 8-connected, the path then pulled straight between cells that
see each other. The navigation process module drives a segment of its route straight when the grid has
it free, around what is in the way when not, and fails, naming the obstacle, when nothing gets through.

The grid is built from the semantic map (the same boxes ``World`` builds), once per run and robot
radius, at a cost that follows the number of objects and the area they cover; no PyBullet query."""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .geometry import FloatArray
from .world import World, solid_size

RESOLUTION = 0.05  # m per cell
OBSTACLE_KINDS = ("static", "button")  # doors are left to the safety field (a closed door is a failure)
MAX_HEIGHT = 2.2  # m: what starts higher than this is not in the base's way


@dataclass(frozen=True)
class OccupancyGrid:
    origin: tuple[float, float]  # world x, y of cell (0, 0)'s centre
    resolution: float
    radius: float  # how far obstacles were grown
    owner: npt.NDArray[np.int32]  # (ny, nx): index into ``names`` of the obstacle a cell is too close to, or -1
    names: tuple[str, ...]

    @property
    def shape(self) -> tuple[int, int]:
        ny, nx = self.owner.shape
        return ny, nx

    def cell(self, point: npt.ArrayLike) -> tuple[int, int]:
        x, y = np.asarray(point, dtype=float)[:2]
        ny, nx = self.shape
        i = int(round((y - self.origin[1]) / self.resolution))
        j = int(round((x - self.origin[0]) / self.resolution))
        return min(max(i, 0), ny - 1), min(max(j, 0), nx - 1)

    def point(self, cell: tuple[int, int]) -> FloatArray:
        i, j = cell
        return np.array([self.origin[0] + j * self.resolution, self.origin[1] + i * self.resolution])

    def inside(self, point: npt.ArrayLike) -> bool:
        x, y = np.asarray(point, dtype=float)[:2]
        ny, nx = self.shape
        x0, y0 = self.origin
        half = self.resolution / 2
        return bool(x0 - half <= x <= x0 + (nx - 1) * self.resolution + half) and bool(
            y0 - half <= y <= y0 + (ny - 1) * self.resolution + half
        )

    def blocked_along(self, a: npt.ArrayLike, b: npt.ArrayLike, *, clear: float = 0.0) -> str | None:
        """The first obstacle the straight way from ``a`` to ``b`` comes too close to, or None; cells
        within ``clear`` of either end do not count (the robot stands there, close to furniture)."""
        pa, pb = np.asarray(a, dtype=float)[:2], np.asarray(b, dtype=float)[:2]
        length = float(np.linalg.norm(pb - pa))
        n = max(1, int(math.ceil(length / (self.resolution / 2))))
        for k in range(n + 1):
            p = pa + (pb - pa) * (k / n)
            if min(float(np.linalg.norm(p - pa)), float(np.linalg.norm(p - pb))) < clear:
                continue
            owner = int(self.owner[self.cell(p)])
            if owner >= 0:
                return self.names[owner]
        return None


def build_grid(world: World, radius: float, *, resolution: float = RESOLUTION) -> OccupancyGrid:
    """The occupancy grid of ``world``'s static bodies grown by ``radius``, over the floor it builds."""
    (x0, y0), (x1, y1) = world._footprint()
    nx = int(math.ceil((x1 - x0) / resolution)) + 1
    ny = int(math.ceil((y1 - y0) / resolution)) + 1
    owner = np.full((ny, nx), -1, dtype=np.int32)
    names: list[str] = []
    for body in world.kinds(*OBSTACLE_KINDS):
        name = world.info[body].name
        obj = world.map.objects.get(name)
        if obj is None or obj.pose is None or obj.size is None:
            continue
        pose, _ = obj.placed()
        w, d, h = solid_size(obj)
        if pose.position[2] - h / 2 > MAX_HEIGHT:
            continue
        rot = pose.matrix()[:2, :2]
        half = np.array([w / 2, d / 2])
        extent = np.abs(rot) @ half + radius
        centre = np.array(pose.position[:2])
        j0, j1 = (
            int(math.floor((centre[0] - extent[0] - x0) / resolution)),
            int(math.ceil((centre[0] + extent[0] - x0) / resolution)),
        )
        i0, i1 = (
            int(math.floor((centre[1] - extent[1] - y0) / resolution)),
            int(math.ceil((centre[1] + extent[1] - y0) / resolution)),
        )
        j0, i0 = max(j0, 0), max(i0, 0)
        j1, i1 = min(j1, nx - 1), min(i1, ny - 1)
        if j1 < j0 or i1 < i0:
            continue
        xs = x0 + np.arange(j0, j1 + 1) * resolution
        ys = y0 + np.arange(i0, i1 + 1) * resolution
        gx, gy = np.meshgrid(xs, ys)
        rel = np.stack([gx - centre[0], gy - centre[1]], axis=-1) @ rot  # into the box's frame
        outside = np.maximum(np.abs(rel) - half, 0.0)
        near = np.hypot(outside[..., 0], outside[..., 1]) <= radius
        patch = owner[i0 : i1 + 1, j0 : j1 + 1]
        index = len(names)
        names.append(name)
        patch[near & (patch < 0)] = index
    return OccupancyGrid((x0, y0), resolution, radius, owner, tuple(names))


NEIGHBOURS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def plan_path(grid: OccupancyGrid, start: npt.ArrayLike, goal: npt.ArrayLike) -> list[FloatArray] | None:
    """A collision-free way from ``start`` to ``goal`` as waypoints (the first after ``start`` .. ``goal``),
    or None when the grid has none. Cells within the robot's radius of either end are free (it stands
    there already, or is sent there by the map)."""
    free = grid.owner < 0
    ny, nx = grid.shape
    s, g = grid.cell(start), grid.cell(goal)
    reach = int(math.ceil(grid.radius / grid.resolution)) + 1
    for ci, cj in (s, g):
        ii, jj = np.ogrid[max(ci - reach, 0) : min(ci + reach + 1, ny), max(cj - reach, 0) : min(cj + reach + 1, nx)]
        disc = (ii - ci) ** 2 + (jj - cj) ** 2 <= reach * reach
        free[max(ci - reach, 0) : min(ci + reach + 1, ny), max(cj - reach, 0) : min(cj + reach + 1, nx)] |= disc
    came: dict[tuple[int, int], tuple[int, int]] = {}
    cost = {s: 0.0}
    frontier: list[tuple[float, tuple[int, int]]] = [(0.0, s)]
    done: set[tuple[int, int]] = set()
    while frontier:
        _, here = heapq.heappop(frontier)
        if here == g:
            break
        if here in done:
            continue
        done.add(here)
        for di, dj in NEIGHBOURS:
            nxt = (here[0] + di, here[1] + dj)
            if not (0 <= nxt[0] < ny and 0 <= nxt[1] < nx) or not free[nxt] or nxt in done:
                continue
            c = cost[here] + (1.4142135 if di and dj else 1.0)
            if c < cost.get(nxt, math.inf):
                cost[nxt] = c
                came[nxt] = here
                heapq.heappush(frontier, (c + math.hypot(nxt[0] - g[0], nxt[1] - g[1]), nxt))
    if g not in cost:
        return None
    cells = [g]
    while cells[-1] != s:
        cells.append(came[cells[-1]])
    cells.reverse()
    points = (
        [np.asarray(start, dtype=float)[:2]]
        + [grid.point(c) for c in cells[1:-1]]
        + [np.asarray(goal, dtype=float)[:2]]
    )
    return _pull_straight(free, grid, points)[1:]


def _pull_straight(free: npt.NDArray[np.bool_], grid: OccupancyGrid, points: list[FloatArray]) -> list[FloatArray]:
    """Drop the waypoints that the one before can see the one after past (string pulling)."""
    out = [points[0]]
    k = 0
    while k < len(points) - 1:
        far = len(points) - 1
        while far > k + 1 and not _visible(free, grid, points[k], points[far]):
            far -= 1
        out.append(points[far])
        k = far
    return out


def _visible(free: npt.NDArray[np.bool_], grid: OccupancyGrid, a: FloatArray, b: FloatArray) -> bool:
    length = float(np.linalg.norm(b - a))
    n = max(1, int(math.ceil(length / (grid.resolution / 2))))
    return all(free[grid.cell(a + (b - a) * (k / n))] for k in range(n + 1))
