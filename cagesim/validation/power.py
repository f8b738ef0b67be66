"""How much a campaign could have caught: discovery with Wilson intervals, escape times, power.

For an analytically *captured* sample physics has no certificate to replay: a
wrong verdict shows only if theory-free shaking finds the escape. What shaking
finds is measured on the analytically *uncaptured* samples, whose escape is
known to exist (their certificate replays check that): the share whose escape
the theory-free trials found, by margin band and escape kind.

The power statement turns those rates into what the campaign could have
caught. Hypothesis ``H(δ)``: the true capture region is the analytic one shrunk
by ``δ`` along its whole boundary (the analytic region is too large by ``δ``).
Under ``H(δ)`` every captured sample at margin ``m < δ`` is truly uncaptured, at
distance ``δ − m`` from the true boundary. Assumptions, stated with every
number:

1. a wrongly captured sample is as easy to shake out as a truly uncaptured
   sample at the same distance from the (true) boundary, so its discovery
   probability is the measured discovery of the band holding ``δ − m``; the
   Wilson 95 % *lower* bound of that band is used (a band with no measurement
   counts as 0);
2. trials at different samples are independent.

Then ``P(at least one contradiction | H(δ)) ≥ 1 − Π_i (1 − p_i)`` over the
captured samples with ``m_i < δ``. If only part of the boundary were wrong, only
the samples near that part count and the probability is lower.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "DEFAULT_DELTAS",
    "Z95",
    "PowerStatement",
    "escape_time_summary",
    "power_statement",
    "wilson",
    "spearman",
    "ranks",
    "implication",
]

#: Two-sided 95 % normal quantile.
Z95 = 1.959963984540054
#: Margins (fractions of D) the report states power for.
DEFAULT_DELTAS: tuple[float, ...] = (0.005, 0.01, 0.02)


def wilson(successes: int, total: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval ``(low, high)`` of a binomial proportion (``(0, 1)`` when ``total`` is 0).

    ``p̂ = k/n``; centre ``(p̂ + z²/2n) / (1 + z²/n)``, half-width
    ``z·sqrt(p̂(1−p̂)/n + z²/4n²) / (1 + z²/n)``.
    """
    if total <= 0:
        return (0.0, 1.0)
    if not 0 <= successes <= total:
        raise ValueError(f"need 0 <= successes <= total, got {successes}, {total}")
    n, p = float(total), successes / total
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass(frozen=True)
class PowerStatement:
    """What a campaign could have caught had the region been too large by ``delta`` (fraction of D).

    Attributes
    ----------
    delta : float
        Fraction of D.
    samples : int
        Captured samples with margin ``< delta · D`` (truly uncaptured under ``H(delta)``).
    probability : float
        Lower bound on the probability of at least one contradiction under ``H(delta)``.
    per_band : dict
        ``{band: [samples, p_low]}``: the wrongly captured samples by band of their distance
        to the true boundary and the discovery lower bound used for them.
    sentence : str
        The plain statement, with its assumptions.
    """

    delta: float
    samples: int
    probability: float
    per_band: Mapping[str, tuple[int, float]]
    sentence: str

    def to_dict(self) -> dict[str, Any]:
        return {
            "delta": self.delta,
            "samples": self.samples,
            "probability": self.probability,
            "per_band": {k: list(v) for k, v in self.per_band.items()},
            "sentence": self.sentence,
        }


def power_statement(
    delta: float,
    captured_margins: Sequence[float],
    discovery_low: Mapping[str, float],
    band_of: Any,
    shaker: str = "theory-free shaking",
) -> PowerStatement:
    """The power of a campaign against ``H(delta)`` (see module docs).

    Parameters
    ----------
    delta : float
        Fraction of D by which the region would be too large.
    captured_margins : sequence of float
        Margins of the captured samples, fractions of D.
    discovery_low : mapping
        Band label → lower bound of the measured discovery probability in that band.
    band_of : callable
        Fraction of D → band label (:func:`cagesim.validation.report.margin_band`).
    shaker : str
        Name of what shook (for the sentence).
    """
    per: dict[str, list[float]] = {}
    miss = 1.0
    n = 0
    for m in captured_margins:
        if not m < delta:
            continue
        n += 1
        band = band_of(max(delta - m, 0.0))
        p = float(discovery_low.get(band, 0.0) or 0.0)
        miss *= 1.0 - p
        per.setdefault(band, [0, p])[0] += 1
    prob = 1.0 - miss if n else 0.0
    pct = f"{100 * delta:g} % D"
    if n == 0:
        sentence = (
            f"Had X been too large by {pct} along its boundary, this campaign could not have shown it: "
            f"no captured sample lies within {pct} of the boundary."
        )
    else:
        sentence = (
            f"Had X been too large by {pct} along its whole boundary, {_samples(n)} within {pct} of it "
            f"would really escape, and {shaker} would have shown at least one contradiction with probability "
            f"≥ {_prob_text(prob)} (assuming each is as easy to shake out as the uncaptured samples measured at the same "
            f"distance from the boundary, at their Wilson 95 % lower bounds, and independent trials; an error on only "
            f"part of the boundary is caught less often)."
        )
    return PowerStatement(delta, n, prob, {k: (int(v[0]), float(v[1])) for k, v in per.items()}, sentence)


def _samples(n: int) -> str:
    return "the 1 captured sample" if n == 1 else f"the {n} captured samples"


def _prob_text(p: float) -> str:
    if 1.0 - p < 1e-6:
        return "0.999999"
    if p >= 0.99:
        digits = min(6, max(2, int(-math.log10(max(1 - p, 1e-12)))))
        return f"{math.floor(p * 10**digits) / 10**digits:.{digits}f}"
    return f"{math.floor(p * 100) / 100:.2f}"


def escape_time_summary(times: Sequence[float], max_time: float) -> dict[str, Any]:
    """Distribution of times to escape (T): count, quantiles, histogram over ``[0, max_time]`` in 10 bins."""
    ts = sorted(float(t) for t in times)
    if not ts:
        return {"count": 0, "median": None, "p90": None, "max": None, "histogram": [0] * 10, "edges": [max_time * k / 10 for k in range(11)]}

    def q(f: float) -> float:
        i = min(len(ts) - 1, max(0, int(math.ceil(f * len(ts))) - 1))
        return ts[i]

    hi = max(max_time, ts[-1])
    edges = [hi * k / 10 for k in range(11)]
    hist = [0] * 10
    for t in ts:
        hist[min(9, int(10 * t / hi))] += 1
    return {"count": len(ts), "median": q(0.5), "p90": q(0.9), "max": ts[-1], "histogram": hist, "edges": edges}


def ranks(values: Sequence[float]) -> list[float]:
    """Ranks 1..n of ``values``, ties at their average rank."""
    order = sorted(range(len(values)), key=lambda i: values[i])
    out = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            out[order[k]] = (i + j) / 2.0 + 1.0
        i = j + 1
    return out


def spearman(x: Sequence[float], y: Sequence[float], z: float = Z95) -> tuple[float, float, float]:
    """Spearman's ρ of paired samples and its 95 % interval by Fisher's z.

    ρ is Pearson's correlation of the (tie-averaged) ranks. The interval is
    ``tanh(atanh(ρ) ± z · 1.06 / sqrt(n − 3))`` (Fieller, Hartley & Pearson 1957: the
    variance of ``atanh`` of Spearman's ρ is about ``1.06 / (n − 3)``). ``nan`` for all three
    when ``n < 4`` or either sample has no spread.
    """
    if len(x) != len(y):
        raise ValueError(f"need paired samples, got {len(x)} and {len(y)}")
    n = len(x)
    nan = math.nan
    if n < 4:
        return (nan, nan, nan)
    rx, ry = ranks(x), ranks(y)
    mx, my = sum(rx) / n, sum(ry) / n
    sxy = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    sxx = sum((a - mx) ** 2 for a in rx)
    syy = sum((b - my) ** 2 for b in ry)
    if sxx <= 0 or syy <= 0:
        return (nan, nan, nan)
    rho = max(-1.0, min(1.0, sxy / math.sqrt(sxx * syy)))
    if abs(rho) >= 1.0:
        return (rho, rho, rho)
    zr, se = math.atanh(rho), 1.06 / math.sqrt(n - 3)
    return (rho, math.tanh(zr - z * se), math.tanh(zr + z * se))


def implication(label: str, found: int, total: int, what: str = "a wrong capture verdict") -> str:
    """The plain reading of a discovery rate: ``what`` at ``label`` would have been seen with
    probability ≥ the Wilson 95 % lower bound of ``found / total``."""
    if total <= 0:
        return f"{what[:1].upper()}{what[1:]} at {label}: no escaping sample measured there, so nothing can be said."
    lo, _ = wilson(found, total)
    return (
        f"{what[:1].upper()}{what[1:]} at {label} would have been seen with probability ≥ {_prob_text(lo)} per sample "
        f"(theory-free discovery there: {found}/{total}, Wilson 95 % lower bound; assuming a wrongly captured "
        f"sample is as easy to shake out as the escaping samples measured at the same margin)."
    )
