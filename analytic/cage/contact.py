"""Leaving a touching start: a first leg that turns and translates the part out of contact.

When robots touch the part at the start, the translations of the part at ``θ = 0`` may be
blocked in every direction (the contact normals positively span the plane) while a motion
that *turns* as it translates separates from every contact. The under-approximation of
:mod:`.slices` cannot start such a motion: its cells hold translations free for a whole slice
of orientations, and near a touching start no translation is free at ``θ = 0``.

:func:`contact_leaving_leg` searches twists ``(v, ω)`` (a translation direction and a rate of
turn, ``|v| + ρ |ω| = 1``) on a grid (``RES.contact_directions`` directions × the turn shares
``RES.contact_turns``), samples the clearance along each at the distances
``RES.contact_reach · D``, and checks the most promising legs exactly with
:func:`.legs.leg_free` (contact allowed at the start: ``floor = −TOL.contact · D``). The leg
ends at a pose with clearance ``c > 0``; an under-approximated slice whose gap is below
``c / 2`` then holds that pose in a free cell, and the verifier's search continues from there.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..tolerance import RES
from .legs import clearances, leg_free
from .scene import Scene

__all__ = ["ContactLeg", "contact_leaving_leg", "contacts", "scan_twists", "separating_twists", "start_clearance", "twists"]

FloatArray = NDArray[np.float64]

#: A checked first leg: its end pose ``(x, y, θ)`` and the clearance there (length unit).
ContactLeg = tuple[FloatArray, float]


def start_clearance(scene: Scene) -> float:
    """The clearance (length unit) of the part at the start: 0 or about it when a robot touches."""
    return float(clearances(scene, scene.start[None, :])[0])


def twists(rho: float) -> FloatArray:
    """(w, 3) float: the unit twists ``(vx, vy, ω)`` tried, ``|v| + ρ |ω| = 1``."""
    n = RES.contact_directions
    ang = 2.0 * math.pi * np.arange(n) / n
    dirs = np.c_[np.cos(ang), np.sin(ang)]
    out: list[list[float]] = []
    for lam in RES.contact_turns:
        if lam >= 1.0:
            out.extend([[0.0, 0.0, 1.0 / rho], [0.0, 0.0, -1.0 / rho]])
            continue
        for d in dirs:
            for sign in ((1.0,) if lam == 0 else (1.0, -1.0)):
                out.append([(1 - lam) * d[0], (1 - lam) * d[1], sign * lam / rho])
    return np.array(out, dtype=float)


def contacts(scene: Scene, band: float) -> tuple[FloatArray, FloatArray]:
    """The robots' contacts with the part at the start: points on the part and unit normals.

    A contact is a (robot, edge) pair whose distance is within ``band`` of ``r`` and within
    ``TOL.contact · D`` of that robot's least edge distance (a robot in a concave corner of the
    part touches two edges). The normal points from the part to the robot (for a point robot on
    the boundary, the edge's outward normal). Returns ``(c, 2)`` points and ``(c, 2)`` normals.
    """
    V = scene.polygon.vertices
    A, B = V, np.roll(V, -1, axis=0)
    E = B - A
    EE = np.maximum(np.einsum("ij,ij->i", E, E), 1e-300)
    pts: list[FloatArray] = []
    nrm: list[FloatArray] = []
    tol = scene.contact_tol
    for p in scene.robots:
        t = np.clip(np.einsum("ij,ij->i", p[None, :] - A, E) / EE, 0.0, 1.0)
        C = A + t[:, None] * E
        d = np.hypot(*(p[None, :] - C).T)
        dmin = float(d.min())
        if dmin - scene.radius > band:
            continue
        for e in np.flatnonzero(d <= dmin + tol).tolist():
            if d[e] > tol:
                n = (p - C[e]) / d[e]
            else:  # on the boundary: the edge's outward normal (counter-clockwise part)
                n = np.array([E[e, 1], -E[e, 0]]) / math.sqrt(EE[e])
            pts.append(C[e])
            nrm.append(n)
    if not pts:
        return np.zeros((0, 2)), np.zeros((0, 2))
    return np.array(pts), np.array(nrm)


def separating_twists(scene: Scene, count: int) -> FloatArray:
    """(w, 3) unit twists (``|v| + ρ |ω| = 1``) that leave every start contact at first order, best first.

    The clearance to a contact at part point ``c`` with normal ``n`` changes at the rate
    ``−(v + ω J (c − x)) · n`` (``J`` the quarter turn, ``x`` the centroid); twists are sampled
    evenly on the sphere (``count`` of them) and ranked by their least rate, kept when positive.
    """
    band = RES.contact_band * scene.D
    C, N = contacts(scene, band)
    if not len(C):
        return np.zeros((0, 3))
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    phi = math.pi * (1.0 + math.sqrt(5.0)) * k
    s = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    U = np.c_[s * np.cos(phi), s * np.sin(phi), z]  # (vx, vy, ρω) on the unit sphere
    U = U / (np.hypot(U[:, 0], U[:, 1]) + np.abs(U[:, 2]))[:, None]
    x = scene.start[:2]
    arm = C - x[None, :]
    Jarm = np.c_[-arm[:, 1], arm[:, 0]] / scene.rho  # per unit of ρω
    rate = -(U[:, None, 0] * N[None, :, 0] + U[:, None, 1] * N[None, :, 1] + U[:, None, 2] * np.einsum("ij,ij->i", Jarm, N)[None, :])
    least = rate.min(axis=1)
    order = np.argsort(-least)
    order = order[least[order] > 0]
    T = U[order]
    T[:, 2] /= scene.rho
    out: FloatArray = T
    return out


def scan_twists(g: FloatArray, floor: float, target: float) -> tuple[NDArray[np.intp], FloatArray, NDArray[np.bool_]]:
    """The sample each twist's leg would end at, from the clearances ``g`` (``(w, s)``, samples outwards).

    A twist's samples are scanned outwards: the scan stops before the first sample below ``floor``,
    or at the first whose best clearance so far reaches ``target``; the best sample scanned (the
    first of equal ones) is kept. Returns its index ``(w,)``, its clearance ``(w,)`` and whether
    it counts ``(w,)`` (a sample was scanned and its clearance is positive).
    """
    W, S = g.shape
    col = np.arange(S)[None, :]
    bad = g < floor
    valid = col < np.where(bad.any(axis=1), bad.argmax(axis=1), S)[:, None]
    run = np.maximum.accumulate(np.where(valid, g, -math.inf), axis=1)
    done = valid & (run >= target)
    last = np.where(done.any(axis=1), done.argmax(axis=1), valid.sum(axis=1) - 1)
    scan = np.where(col <= last[:, None], g, -math.inf)
    at = np.argmax(scan, axis=1)
    best: FloatArray = scan[np.arange(W), at]
    return at, best, (last >= 0) & (best > 0)


def contact_leaving_leg(scene: Scene, target: float) -> ContactLeg | None:
    """A leg from the start to a pose with positive clearance, proved free (contact allowed), or None.

    Parameters
    ----------
    scene : Scene
    target : float
        Clearance (length unit) worth reaching: a twist stops at its first sample with at least
        this much (else at its best sample).

    Returns
    -------
    (pose, clearance) or None
        The end pose ``(x, y, θ)`` of the leg (θ small, either sign) and its clearance
        ``c > 0``; None when no tried twist could be proved to leave contact.
    """
    start = scene.start
    T = np.vstack([separating_twists(scene, RES.contact_samples)[: RES.contact_best], twists(scene.rho)])
    reach = np.asarray(RES.contact_reach, dtype=float) * scene.D
    poses = start[None, None, :] + reach[None, :, None] * T[:, None, :]
    floor = -scene.contact_tol
    # sample outwards, distance by distance, only the twists whose scan goes on (the others' later
    # samples are never looked at: −inf, as below the floor)
    g = np.full((len(T), len(reach)), -math.inf)
    live = np.arange(len(T))
    best_so_far = np.full(len(T), -math.inf)
    for s in range(len(reach)):
        if not len(live):
            break
        gs = clearances(scene, poses[live, s])
        g[live, s] = gs
        best_so_far[live] = np.maximum(best_so_far[live], gs)
        live = live[(gs >= floor) & (best_so_far[live] < target)]
    at, best, ok = scan_twists(g, floor, target)
    cands = [
        (-min(b, target), float(reach[a]), w, a)  # prefer the clearance reached (capped at the target), then the shorter leg
        for w, (a, b, y) in enumerate(zip(at.tolist(), best.tolist(), ok.tolist()))
        if y
    ]
    cands.sort()
    g0 = float(clearances(scene, start[None])[0])
    for _, _, w, a in cands[: RES.contact_tries]:
        end = poses[w, a]
        if leg_free(scene, start, end, floor, ends=(g0, float(g[w, a]))):
            return np.array(end, dtype=float), float(g[w, a])
    return None
