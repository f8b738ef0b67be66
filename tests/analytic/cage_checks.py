"""Independent checks for the cage verifier's certificates (written without its code).

* :func:`swept_collision_free`: dense sampling of poses along the straight interpolation
  between consecutive path poses, exact shapely distances at each sample;
* :func:`hull_escaped`: the harness's escape test (convex hulls disjoint), by shapely.
"""

from __future__ import annotations

import math

import numpy as np
import shapely


def place(vertices: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Vertices of the polygon (given at θ = 0) at pose (x, y, θ) of its area centroid."""
    poly = shapely.Polygon(vertices)
    c = np.array(poly.centroid.coords[0])
    x, y, t = pose
    R = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    return (vertices - c) @ R.T + np.array([x, y])


def swept_collision_free(
    vertices: np.ndarray, robots: np.ndarray, radius: float, path: np.ndarray, *, obstacles=(), step: float, slack: float
) -> tuple[bool, str]:
    """True when every sampled pose keeps each robot at least ``radius − slack − step`` from the part.

    Poses are sampled so that no point of the part moves more than ``step`` between samples
    (so a collision deeper than ``slack + step`` anywhere along the motion would be seen).
    Distances are signed (negative inside the part), so point robots are covered too.
    """
    vertices = np.asarray(vertices, float)
    c = np.array(shapely.Polygon(vertices).centroid.coords[0])
    rho = float(np.max(np.hypot(*(vertices - c).T)))
    pts = shapely.points(np.asarray(robots, float))
    obs = [shapely.Polygon(o) for o in obstacles]
    for k in range(len(path) - 1):
        a, b = path[k], path[k + 1]
        disp = math.hypot(b[0] - a[0], b[1] - a[1]) + rho * abs(b[2] - a[2])
        n = max(1, int(math.ceil(disp / step)))
        for s in np.linspace(0.0, 1.0, n + 1):
            q = a + (b - a) * s
            poly = shapely.Polygon(place(vertices, q))
            d = shapely.distance(poly.exterior, pts)
            inside = shapely.contains(poly, pts)
            sd = np.where(inside, -d, d)
            if np.any(sd < radius - slack - step):
                i = int(np.argmin(sd))
                return False, f"robot {i} at distance {sd[i]:.3g} from the part at pose {q.tolist()} (segment {k})"
            for j, o in enumerate(obs):
                if poly.intersection(o).area > slack * step:
                    return False, f"obstacle {j} overlaps the part at pose {q.tolist()}"
    return True, ""


def hull_escaped(vertices: np.ndarray, robots: np.ndarray, radius: float, pose: np.ndarray, obstacles=()) -> bool:
    """Convex hull of the placed part disjoint from the convex hull of the robot discs and obstacles."""
    part = shapely.MultiPoint(place(np.asarray(vertices, float), pose)).convex_hull
    discs = [shapely.Point(*p).buffer(radius, quad_segs=64) if radius > 0 else shapely.Point(*p) for p in robots]
    others = shapely.union_all(discs + [shapely.Polygon(o) for o in obstacles]).convex_hull
    return bool(part.disjoint(others))
