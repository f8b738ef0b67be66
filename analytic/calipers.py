"""Critical orientations of a canonical motion: the rotating-calipers sweep of Lemma 5.

Erickson et al., Section IV-A. A convex polygon ``G`` (the grown polygon
``P ⊕ disc(r)``; robots are then points) touches the robots ``a`` and ``b``. As the
orientation θ changes monotonically the polygon slides so that it keeps touching
both; in the *body frame* (world coordinates of the initial placement) this is the
chord ``a'(θ) b'(θ)`` of ``G`` of fixed length ``L = |ab|`` and direction
``u(θ) = R(−θ) ê`` (``ê`` the unit vector from ``a`` to ``b``) sliding on ``∂G``.
The world pose of the polygon at θ is ``x ↦ R(θ) x + a − R(θ) a'(θ)``.

While ``a'`` stays on edge ``i`` and ``b'`` on edge ``j`` of ``G`` the chord is
given in closed form: ``a'(θ) = v_i + s(θ) e_i`` with
``s(θ) = A + B cos θ + C sin θ`` (and ``b'`` similarly with a parameter ``t``).
The edge pair changes exactly when ``s`` or ``t`` leaves ``[0, 1]`` (a *primary
event*: an endpoint of one edge of ``A_θ`` crosses an edge of ``B_θ``); each of
the four candidate events solves ``α + β cos θ + γ sin θ = 0`` in closed form, so
an event costs O(1) and a direction O(p) after the O(n) set-up (locating the
initial contact edges). The sweep stops at the escape angle σ (the first θ with
``A_θ ∩ B_θ = ∅``, i.e. ``b − a ∉ R(θ) (G ⊕ −G)``, solved from the radial
function of ``G ⊕ −G`` in :func:`first_exit_angles`) or at ``±2π``.

Degenerate situations (parallel contact edges, both robots on one edge, contacts
at vertices, events at the same angle) are resolved by re-solving the chord
directly (:func:`solve_chord`, O(n log n)) a hair after the event and choosing the
chord nearest to the current one; this never happens in general position.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import NamedTuple, cast

import numpy as np
from numpy.typing import NDArray

from .tolerance import RES, TOL, Tolerance

__all__ = [
    "ContactFeature",
    "FeatureKind",
    "CanonicalSweep",
    "CriticalOrientations",
    "sweep_critical_orientations",
    "first_exit_angles",
    "first_exit_angles_both",
    "solve_chord",
    "contact_feature",
    "trig_roots",
]

FloatArray = NDArray[np.float64]
TWO_PI = 2.0 * math.pi


class FeatureKind(enum.StrEnum):
    """What a robot touches: an edge or a vertex of the grown polygon (compares equal to ``"edge"`` / ``"vertex"``)."""

    EDGE = "edge"
    VERTEX = "vertex"


class ContactFeature(NamedTuple):
    """Where a robot touches the grown polygon: ``kind`` (:class:`FeatureKind`), ``index`` its index in ``G``."""

    kind: FeatureKind
    index: int  # type: ignore[assignment]  # the public field name shadows tuple.index


class _Param(enum.StrEnum):
    """Which chord parameter of a :class:`_Pair`: ``S`` on edge ``i`` (robot ``a``), ``T`` on edge ``j`` (robot ``b``)."""

    S = "s"
    T = "t"


# Module constants: looking a member up on an Enum class costs a descriptor call, too slow
# for the per-event code of the sweep.
_S = _Param.S
_T = _Param.T


@dataclass(frozen=True, eq=False)
class CanonicalSweep:
    """The canonical motion in one direction.

    Attributes
    ----------
    direction : int
        ``+1`` counter-clockwise (θ increasing), ``−1`` clockwise.
    angles : (k,) float
        Critical orientations in sweep order (``|θ|`` increasing; negative for
        ``direction = −1``), radians. Events at ``θ = 0`` are not listed.
    edges : (k + 1, 2) int
        Edge of ``G`` touching ``a`` and ``b`` on each interval between
        consecutive entries of :attr:`breaks` (edge ``i`` runs from vertex ``i`` to ``i + 1``).
    changed : (k,) int8
        Which contact changed edge at each event: 0 for ``a``, 1 for ``b``.
    vertex : (k,) int
        The vertex of ``G`` that contact passes at the event.
    escape_angle : float or None
        σ: first orientation (in this direction) where ``A_θ ∩ B_θ = ∅``.
    end_angle : float
        σ when it exists, else ``2π · direction``.
    coeffs : (k + 1, 3) float
        ``(A, B, C)`` per interval: ``a'(θ) = v_i + (A + B cos θ + C sin θ) e_i``.
    slide_angles : (s,) float
        Orientations where the polygon *slides*: an edge of ``G`` longer than ``|ab|``
        lies on both robots and the contact pose jumps along it (a pure translation
        at fixed θ, part of the canonical motion). Usually empty.
    slide_shift : (s, 2) float
        World translation of the polygon during each slide.
    slide_interval : (s,) int
        Index of the interval that starts after each slide (``k − 1`` before it).
    best_effort : (e,) float
        Angles of degenerate events where no re-solved chord passed the validity
        check and the sweep went on with its best guess (empty in every test case;
        non-empty means the intervals near these angles deserve suspicion).
    """

    direction: int
    angles: FloatArray
    edges: NDArray[np.int64]
    changed: NDArray[np.int8]
    vertex: NDArray[np.int64]
    escape_angle: float | None
    end_angle: float
    coeffs: FloatArray
    slide_angles: FloatArray = field(default_factory=lambda: np.zeros(0))
    slide_shift: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    slide_interval: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    best_effort: FloatArray = field(default_factory=lambda: np.zeros(0))

    @property
    def count(self) -> int:
        """Number of critical orientations (events) in this direction."""
        return int(len(self.angles))

    @property
    def breaks(self) -> FloatArray:
        """(k + 2,) float: ``[0, *angles, end_angle]``, the interval boundaries in sweep order."""
        return np.concatenate([[0.0], self.angles, [self.end_angle]])


@dataclass(frozen=True, eq=False)
class CriticalOrientations:
    """Critical orientations of both canonical motions (Lemma 5).

    Attributes
    ----------
    ccw, cw : CanonicalSweep
        Counter-clockwise (θ ≥ 0) and clockwise (θ ≤ 0) sweeps.
    initial : tuple of ContactFeature
        Features of ``G`` touched by ``a`` and ``b`` at θ = 0.
    """

    ccw: CanonicalSweep
    cw: CanonicalSweep
    initial: tuple[ContactFeature, ContactFeature]

    @property
    def count(self) -> int:
        """Total number of critical orientations over both directions."""
        return self.ccw.count + self.cw.count

    @property
    def escape_angles(self) -> tuple[float | None, float | None]:
        """``(σ_ccw, σ_cw)``; ``None`` where no escape angle exists."""
        return (self.ccw.escape_angle, self.cw.escape_angle)

    def sweep(self, direction: int) -> CanonicalSweep:
        """The sweep for ``direction`` (+1 or −1)."""
        return self.ccw if direction > 0 else self.cw


# ----------------------------------------------------------------------------- helpers
def trig_roots(alpha: FloatArray, beta: FloatArray, gamma: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Roots of ``α + β cos θ + γ sin θ = 0`` (elementwise), as two arrays mod 2π (NaN: none).

    ``β cos θ + γ sin θ = R cos(θ − φ)`` so ``θ = φ ± arccos(−α / R)``; a root
    pair is reported when ``|α| ≤ R`` (a double root when equal).
    """
    alpha = np.asarray(alpha, dtype=float)
    R = np.hypot(beta, gamma)
    phi = np.arctan2(gamma, beta)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = -alpha / R
    ok = np.abs(ratio) <= 1.0
    ac = np.arccos(np.clip(ratio, -1.0, 1.0))
    r1 = np.where(ok, phi + ac, np.nan)
    r2 = np.where(ok, phi - ac, np.nan)
    return r1, r2


def first_exit_angles_both(normals: FloatArray, widths: FloatArray, w: FloatArray, angle_tol: float) -> dict[int, FloatArray]:
    """First θ in each direction where ``R(−θ) w`` leaves ``Q = G ⊕ −G``: ``{+1: (m,) ≥ 0, −1: (m,) ≤ 0}``.

    ``Q = {x : |n_k · x| ≤ w_k ∀k}`` with ``n_k`` the unit edge normals of ``G`` and
    ``w_k`` its width across them. For ``ρ = |w| > w_k`` the constraint ``k`` is
    violated on arcs of half-width ``β = arccos(w_k / ρ)`` around ``θ = γ − ν_k + mπ``
    (γ, ν the angles of ``w``, ``n_k``); the first entry into such an arc is closed
    form: ``(γ − ν_k − β) mod π`` counter-clockwise, ``−((−β − γ + ν_k) mod π)``
    clockwise. Used for the escape angle (``w = b − a``) and for the ``ac`` / ``bc``
    escapes (``w = c − a``, ``c − b``): ``A_θ ∩ C_θ = ∅ ⇔ c − a ∉ R(θ) Q``.
    Vectors assumed inside ``Q`` at θ = 0; exits found within ``angle_tol`` of
    θ = 0 from a state already (marginally) outside are reported as 0;
    ``±inf`` when never.
    """
    w = np.atleast_2d(np.asarray(w, dtype=float))
    rho = np.hypot(w[:, 0], w[:, 1])
    gam = np.arctan2(w[:, 1], w[:, 0])
    nu = np.arctan2(normals[:, 1], normals[:, 0])
    ccw = np.full(len(w), np.inf)
    cw = np.full(len(w), np.inf)
    chunk = max(1, 1_000_000 // max(1, len(nu)))
    for s in range(0, len(w), chunk):
        r = rho[s : s + chunk, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = widths[None, :] / r
        viol = ratio < 1.0
        if not viol.any():
            continue
        beta = np.arccos(np.minimum(ratio, 1.0))
        psi0 = gam[s : s + chunk, None] - nu[None, :]
        for out, t in ((ccw, np.mod(psi0 - beta, math.pi)), (cw, np.mod(-beta - psi0, math.pi))):
            t = np.where(t > math.pi - angle_tol, 0.0, t)
            out[s : s + chunk] = np.where(viol, t, np.inf).min(axis=1)
    return {1: ccw, -1: -cw}


def first_exit_angles(normals: FloatArray, widths: FloatArray, w: FloatArray, direction: int, angle_tol: float) -> FloatArray:
    """First θ in ``direction`` (+1 / −1) where ``R(−θ) w`` leaves ``G ⊕ −G``; see :func:`first_exit_angles_both`.

    Parameters
    ----------
    normals : (n, 2) float
    widths : (n,) float
    w : (m, 2) float
    direction : int
    angle_tol : float

    Returns
    -------
    (m,) float
        Signed exit angle (≥ 0 for +1, ≤ 0 for −1); ``±inf`` if never.
    """
    return first_exit_angles_both(normals, widths, w, angle_tol)[1 if direction > 0 else -1]


def contact_feature(V: FloatArray, p: FloatArray, tol: float) -> ContactFeature:
    """The vertex (within ``tol``) or else the nearest edge of the polygon ``V`` at the boundary point ``p``."""
    d = np.hypot(*(V - p).T)
    k = int(np.argmin(d))
    if d[k] <= tol:
        return ContactFeature(FeatureKind.VERTEX, k)
    E = np.roll(V, -1, axis=0) - V
    t = np.clip(((p - V) * E).sum(axis=1) / (E * E).sum(axis=1), 0.0, 1.0)
    dist = np.hypot(*(V + t[:, None] * E - p).T)
    return ContactFeature(FeatureKind.EDGE, int(np.argmin(dist)))


def _chains(V: FloatArray, u: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Rotated coordinates (x along ``u``, y along ``u⊥``) of the right and left chains of ``V``."""
    x = V @ u
    y = V @ np.array([-u[1], u[0]])
    n = len(V)
    lo = int(np.argmin(y))
    hi = int(np.argmax(y))
    # right chain: CCW from lo to hi (interior on its left, i.e. it is the x-max side)
    idx_r = (lo + np.arange(((hi - lo) % n) + 1)) % n
    idx_l = (hi + np.arange(((lo - hi) % n) + 1)) % n
    idx_l = idx_l[::-1]  # now from lo to hi as well
    return y[idx_r], x[idx_r], y[idx_l], x[idx_l]


def _interp_chain(yc: FloatArray, xc: FloatArray, h: FloatArray, side: int) -> FloatArray:
    """x of a monotone chain at heights ``h``; on horizontal runs take the extreme (side=+1 max, −1 min)."""
    # np.interp needs increasing xp; collapse equal heights to their extreme x.
    keep_y, inv = np.unique(yc, return_inverse=True)
    ext = np.full(len(keep_y), -np.inf if side > 0 else np.inf)
    if side > 0:
        np.maximum.at(ext, inv, xc)
    else:
        np.minimum.at(ext, inv, xc)
    if len(keep_y) == 1:
        return np.full(len(h), ext[0])
    return cast("FloatArray", np.interp(h, keep_y, ext))


def solve_chord(V: FloatArray, u: FloatArray, L: float) -> list[tuple[FloatArray, FloatArray]]:
    """All chords ``(a', b')`` of the convex polygon ``V`` with ``b' − a' = L u`` (``u`` unit).

    The chord length ``ℓ(h)`` across lines parallel to ``u`` is concave and
    piecewise linear in the offset ``h``; ``ℓ(h) = L`` has at most two roots (the
    two vertices of ``A_θ ∩ B_θ``). Returns 0, 1 or 2 chords, low offset first.
    O(n log n).
    """
    yr, xr, yl, xl = _chains(V, u)
    hs = np.unique(np.concatenate([yr, yl]))
    ell = _interp_chain(yr, xr, hs, +1) - _interp_chain(yl, xl, hs, -1)
    f = ell - L
    if f.max() < 0:
        return []
    roots: list[float] = []
    k = int(np.argmax(f))
    # low root: last sign change below the peak; high root: first above.
    below = np.flatnonzero(f[: k + 1] < 0)
    if len(below):
        i = int(below[-1])
        roots.append(hs[i] + (hs[i + 1] - hs[i]) * (-f[i]) / (f[i + 1] - f[i]))
    else:
        roots.append(hs[0])
    above = np.flatnonzero(f[k:] < 0)
    if len(above):
        i = k + int(above[0])
        roots.append(hs[i - 1] + (hs[i] - hs[i - 1]) * f[i - 1] / (f[i - 1] - f[i]))
    else:
        roots.append(hs[-1])
    uperp = np.array([-u[1], u[0]])
    out = []
    for h in roots:
        xa = float(_interp_chain(yl, xl, np.array([h]), -1)[0])
        ap = xa * u + h * uperp
        out.append((ap, ap + L * u))
    return out


def _edge_of(V: FloatArray, E: FloatArray, p: FloatArray) -> int:
    t = np.clip(((p - V) * E).sum(axis=1) / (E * E).sum(axis=1), 0.0, 1.0)
    return int(np.argmin(np.hypot(*(V + t[:, None] * E - p).T)))


# --------------------------------------------------------------------------- the sweep
class _Pair:
    """Closed-form chord on the edge pair (i, j): ``s(θ) = A + B cos θ + C sin θ`` (a' on edge i), ``t`` likewise."""

    __slots__ = ("i", "j", "A", "B", "C", "At", "Bt", "Ct", "ok")

    def __init__(self, i: int, j: int, A: float = 0.0, B: float = 0.0, C: float = 0.0,
                 At: float = 0.0, Bt: float = 0.0, Ct: float = 0.0, ok: bool = True) -> None:
        self.i, self.j, self.A, self.B, self.C, self.At, self.Bt, self.Ct, self.ok = i, j, A, B, C, At, Bt, Ct, ok


def _pair(V: list[list[float]], E: list[list[float]], ehat: tuple[float, float], L: float, i: int, j: int, cross_tol: float) -> _Pair:
    eix, eiy = E[i]
    ejx, ejy = E[j]
    D = eix * ejy - eiy * ejx
    if abs(D) <= cross_tol:
        return _Pair(i, j, ok=False)
    dvx = V[j][0] - V[i][0]
    dvy = V[j][1] - V[i][1]
    ux, uy = ehat
    Ks = dvx * ejy - dvy * ejx
    Kt = -(dvx * eiy - dvy * eix)
    ex_j = ux * ejy - uy * ejx
    ed_j = ux * ejx + uy * ejy
    ex_i = ux * eiy - uy * eix
    ed_i = ux * eix + uy * eiy
    return _Pair(i, j, Ks / D, -L * ex_j / D, -L * ed_j / D, -Kt / D, -L * ex_i / D, -L * ed_i / D)


def _param(p: _Pair, th: float, which: _Param) -> tuple[float, float]:
    c, s = math.cos(th), math.sin(th)
    if which is _S:
        return p.A + p.B * c + p.C * s, -p.B * s + p.C * c
    return p.At + p.Bt * c + p.Ct * s, -p.Bt * s + p.Ct * c


def _valid_start(p: _Pair, th: float, d: int, ptol: float) -> bool:
    """The pair's chord is on both edges at ``th`` and does not leave them at once in direction ``d`` (0: no direction)."""
    if not p.ok:
        return False
    c, s = math.cos(th), math.sin(th)
    for A, B, C in ((p.A, p.B, p.C), (p.At, p.Bt, p.Ct)):
        val = A + B * c + C * s
        der = -B * s + C * c
        if val < -ptol or val > 1 + ptol:
            return False
        # at an end of the edge the parameter must not be leaving (tangency, |der| ≤ ptol, is fine)
        if val <= ptol and der * d < -ptol:
            return False
        if val >= 1 - ptol and der * d > ptol:
            return False
    return True


def _next_event(p: _Pair, th: float, d: int, limit: float, atol: float) -> tuple[float, _Param, int] | None:
    """First exit of ``s`` or ``t`` from [0, 1] after ``th`` (within ``limit``, sweep order).

    ``B cos θ + C sin θ = R cos(θ − φ)``; at the root ``φ + ε·arccos(·)`` (ε = ±1) its
    derivative is ``−ε R sin(arccos(·))``, so the exiting root of each equation is
    known without evaluating derivatives: leaving through 1 needs ``d·s' > 0``
    (ε = −d), leaving through 0 needs ``d·s' < 0`` (ε = +d).
    """
    best_delta = math.inf
    best: tuple[float, _Param, int] | None = None
    for which, A, B, C in ((_S, p.A, p.B, p.C), (_T, p.At, p.Bt, p.Ct)):
        R = math.hypot(B, C)
        if R == 0.0:
            continue
        phi = math.atan2(C, B)
        for target, eps in ((1, -d), (0, d)):
            ratio = (target - A) / R
            if ratio >= 1.0 or ratio <= -1.0:
                continue  # no crossing, or a tangency (not an exit)
            r = phi + eps * math.acos(ratio)
            delta = (d * (r - th)) % TWO_PI
            if delta > TWO_PI - atol:
                delta = 0.0
            if delta < best_delta:
                best_delta = delta
                best = (th + d * delta, which, target)
    if best is None or d * (best[0] - limit) > 0:
        return None
    return best


def sweep_critical_orientations(
    V: FloatArray,
    a: FloatArray,
    b: FloatArray,
    direction: int,
    escape_angle: float | None,
    diameter: float,
    tol: Tolerance = TOL,
    max_events: int | None = None,
) -> CanonicalSweep:
    """Run the rotating-calipers sweep of the canonical motion in one direction.

    Parameters
    ----------
    V : (n, 2) float
        Counter-clockwise vertices of the convex (grown) polygon ``G``.
    a, b : (2,) float
        Robot positions on ``∂G``.
    direction : int
        +1 counter-clockwise, −1 clockwise.
    escape_angle : float or None
        σ in this direction (from :func:`first_exit_angles`), where the sweep stops.
    diameter : float
        ``D`` of ``G`` (scale of the tolerances).
    max_events : int, optional
        Event budget (default :meth:`Resolution.sweep_event_cap`); exceeding it raises.
    """
    return _Sweep(V, a, b, direction, escape_angle, diameter, tol, max_events).run()


class _Sweep:
    """State of one canonical sweep (:func:`sweep_critical_orientations`), split into steps.

    The chord ``a'b'`` of length ``L = |ab|`` is followed edge pair by edge pair
    (:class:`_Pair`, closed form in θ); :meth:`run` steps from event to event and, where a
    closed-form pair stops being valid (degenerate events), :meth:`_resolve` re-solves the
    chord a hair later on the same branch (:meth:`_fallback`).
    """

    def __init__(
        self,
        V: FloatArray,
        a: FloatArray,
        b: FloatArray,
        direction: int,
        escape_angle: float | None,
        diameter: float,
        tol: Tolerance,
        max_events: int | None,
    ) -> None:
        self.d = 1 if direction > 0 else -1
        self.V = V
        self.a = a
        self.b = b
        self.n = n = len(V)
        self.E = E = np.roll(V, -1, axis=0) - V
        Lvec = b - a
        self.L = float(np.hypot(*Lvec))
        self.ehat = ehat = Lvec / self.L
        self.Vl: list[list[float]] = V.tolist()
        self.El: list[list[float]] = E.tolist()
        self.eh = (float(ehat[0]), float(ehat[1]))
        self.escape_angle = escape_angle
        self.end = escape_angle if escape_angle is not None else self.d * TWO_PI
        self.diameter = diameter
        self.tol = tol
        self.cross_tol = tol.angle * float((E * E).sum(axis=1).max())  # |e_i × e_j|: edges parallel within tol.angle
        self.cap = max_events if max_events is not None else RES.sweep_event_cap(n)
        self.misses: list[float] = []  # degenerate events resolved by a best guess (see CanonicalSweep.best_effort)
        self.slides: list[tuple[float, float, float, int]] = []

    # ------------------------------------------------------------------ chord helpers
    def _pair(self, i: int, j: int) -> _Pair:
        return _pair(self.Vl, self.El, self.eh, self.L, i, j, self.cross_tol)

    def _u_at(self, t: float) -> FloatArray:
        c, s = math.cos(t), math.sin(t)
        ehat = self.ehat
        return np.array([c * ehat[0] + s * ehat[1], -s * ehat[0] + c * ehat[1]])

    def _rank_of(self, t: float, ap: FloatArray) -> int:
        """Branch of the chord starting at ``ap``: 0 = lower offset root of ℓ(h) = L, 1 = upper."""
        u = self._u_at(t)
        chords = solve_chord(self.V, u, self.L)
        if len(chords) < 2:
            return 0
        uperp = np.array([-u[1], u[0]])
        h = float(uperp @ ap)
        return int(np.argmin([abs(float(uperp @ ch[0]) - h) for ch in chords]))

    def _fallback(self, th: float, ap: FloatArray, rank: int | None = None) -> tuple[_Pair | None, float]:
        """Re-solve the chord a hair after ``th`` on the same branch as the chord at ``ap``.

        The branch (which root of the concave chord-length function) is the label that
        is continuous in θ; where a chord reaches an edge of G parallel to it and longer
        than L, the contact point jumps along that edge (the polygon *slides* with both
        robots on the edge), which a nearest-chord rule would get wrong.
        """
        V, E, d, probe = self.V, self.E, self.d, self.tol.probe
        if rank is None:
            rank = self._rank_of(th, ap)
        last: tuple[_Pair | None, float] = (None, th)
        for step in (probe / RES.probe_spread, probe, probe * RES.probe_spread):
            t2 = th + d * step
            if d * (t2 - self.end) >= 0:
                return last
            chords = solve_chord(V, self._u_at(t2), self.L)
            if not chords:
                return last  # A_θ ∩ B_θ = ∅ just after th
            ap2, bp2 = chords[min(rank, len(chords) - 1)]
            p = self._pair(_edge_of(V, E, ap2), _edge_of(V, E, bp2))
            if _valid_start(p, t2, d, RES.probe_param_slack * self.tol.param):
                return p, t2
            if p.ok:
                last = (p, t2)
        self.misses.append(th)
        return last  # best effort: the chord's edges a little after th

    def _point_a(self, p: _Pair, t: float) -> FloatArray:
        sv, _ = _param(p, t, _S)
        return cast("FloatArray", self.V[p.i] + sv * self.E[p.i])

    def _candidates(self, pt: FloatArray) -> list[int]:
        """Candidate edges at a contact: its edge, or both edges at its vertex."""
        f = contact_feature(self.V, pt, self.tol.length(self.diameter, "coincide"))
        return [f.index] if f.kind is FeatureKind.EDGE else [(f.index - 1) % self.n, f.index]

    def _note_slide(self, t: float, old_ap: FloatArray, new: _Pair, k: int) -> None:
        delta = self._point_a(new, t) - old_ap
        if float(np.hypot(*delta)) > self.tol.length(self.diameter, "contact"):  # shorter jumps are rounding of θ_e
            c, s = math.cos(t), math.sin(t)
            shift = -np.array([c * delta[0] - s * delta[1], s * delta[0] + c * delta[1]])
            self.slides.append((t, float(shift[0]), float(shift[1]), k))

    # ------------------------------------------------------------------ steps
    def _initial_pair(self) -> tuple[_Pair | None, _Pair | None, float]:
        """``(pair, static, search_from)``: the edge pair valid just after θ = 0 in this direction
        (re-solved a hair later if none of the contact candidates is), and a pair holding the
        chord at θ = 0 whatever the direction."""
        ptol = self.tol.param
        pair: _Pair | None = None
        static: _Pair | None = None
        for i in self._candidates(self.a):
            for j in self._candidates(self.b):
                p = self._pair(i, j)
                if static is None and _valid_start(p, 0.0, 0, ptol):
                    static = p
                if _valid_start(p, 0.0, self.d, ptol):
                    pair = p
                    break
            if pair is not None:
                break
        search_from = 0.0
        if pair is None:
            pair, search_from = self._fallback(0.0, self.a)
        esc = self.escape_angle
        if pair is None and static is not None and not (esc is not None and abs(esc) <= RES.zero_escape_probes * self.tol.probe):
            # A_θ ∩ B_θ ≠ ∅ just after 0 (closed-form σ), yet no re-solved chord validated: go on
            # with the chord at θ = 0 (never seen in the tests; recorded for diagnosis).
            self.misses.append(0.0)
            pair = static
        return pair, static, search_from

    def _escape_at_zero(self, static: _Pair | None) -> CanonicalSweep:
        """No chord just after θ = 0 in this direction: the escape angle is (numerically) 0."""
        V, E = self.V, self.E
        f = (static.i, static.j) if static is not None else (_edge_of(V, E, self.a), _edge_of(V, E, self.b))
        cf = (static.A, static.B, static.C) if static is not None else (0.0, 0.0, 0.0)
        return CanonicalSweep(self.d, np.zeros(0), np.array([f], dtype=np.int64), np.zeros(0, np.int8),
                              np.zeros(0, np.int64), 0.0, 0.0, np.array([cf], dtype=float))

    def _resolve(self, pair: _Pair, th: float, events: int) -> tuple[_Pair, float] | None:
        """Re-solve the chord after the degenerate event at ``th``; ``None``: no chord beyond (σ)."""
        d = self.d
        ap_old = self._point_a(pair, th)
        # the branch is read a hair *before* the event, where the current chord is regular
        t_before = th - d * self.tol.probe
        if d * t_before > 0:
            rank = self._rank_of(t_before, self._point_a(pair, t_before))
        else:
            rank = self._rank_of(th, ap_old)
        fb, t_ok = self._fallback(th, ap_old, rank)
        if fb is None:
            return None
        self._note_slide(th, ap_old, fb, events)
        return fb, t_ok

    def run(self) -> CanonicalSweep:
        """Step from critical orientation to critical orientation up to the end angle."""
        pair, static, search_from = self._initial_pair()
        if pair is None:
            return self._escape_at_zero(static)
        d, n, ptol, atol = self.d, self.n, self.tol.param, self.tol.angle
        Vl, El, eh, L, cross_tol, end = self.Vl, self.El, self.eh, self.L, self.cross_tol, self.end
        angles: list[float] = []
        edges: list[tuple[int, int]] = []
        coeffs: list[tuple[float, float, float]] = []
        changed: list[int] = []
        vertex: list[int] = []
        self._note_slide(0.0, self.a, pair, 0)
        th = 0.0
        stalled = 0  # consecutive events at one angle (degenerate chords along an edge)
        while True:
            ev = _next_event(pair, search_from, d, end, atol)
            edges.append((pair.i, pair.j))
            coeffs.append((pair.A, pair.B, pair.C))
            if ev is None or d * (ev[0] - end) >= -atol:
                break
            stalled = stalled + 1 if ev[0] == th else 0
            th, which, target = ev
            search_from = th
            if len(angles) >= self.cap:
                raise RuntimeError(f"critical-orientation sweep exceeded {self.cap} events (n = {n})")
            i, j = pair.i, pair.j
            if which is _S:
                vtx = (i + 1) % n if target == 1 else i
                i = (i + 1) % n if target == 1 else (i - 1) % n
                changed.append(0)
            else:
                vtx = (j + 1) % n if target == 1 else j
                j = (j + 1) % n if target == 1 else (j - 1) % n
                changed.append(1)
            vertex.append(vtx)
            angles.append(th)
            new = _pair(Vl, El, eh, L, i, j, cross_tol)
            if stalled > RES.sweep_stall or not _valid_start(new, th, d, ptol):
                resolved = self._resolve(pair, th, len(angles))
                if resolved is None:
                    self.end = th  # no chord beyond: the escape angle, within the angular tolerance
                    self.escape_angle = th
                    break
                new, search_from = resolved  # the re-solved pair is validated from there on
                stalled = 0
            pair = new
        return self._result(angles, edges, changed, vertex, coeffs)

    def _result(
        self,
        angles: list[float],
        edges: list[tuple[int, int]],
        changed: list[int],
        vertex: list[int],
        coeffs: list[tuple[float, float, float]],
    ) -> CanonicalSweep:
        sl = np.array(self.slides, dtype=float).reshape(-1, 4)
        return CanonicalSweep(
            direction=self.d,
            angles=np.array(angles, dtype=float),
            edges=np.array(edges, dtype=np.int64).reshape(-1, 2),
            changed=np.array(changed, dtype=np.int8),
            vertex=np.array(vertex, dtype=np.int64),
            escape_angle=self.escape_angle,
            end_angle=float(self.end),
            coeffs=np.array(coeffs, dtype=float).reshape(-1, 3),
            slide_angles=sl[:, 0].copy(),
            slide_shift=sl[:, 1:3].copy(),
            slide_interval=sl[:, 3].astype(np.int64),
            best_effort=np.array(self.misses, dtype=float),
        )
