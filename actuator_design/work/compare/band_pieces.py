"""The literature band as exact pieces: intervals on which one row forms each edge.

Between consecutive *breakpoints* — the ends of the range, the ends of each row's valid length
range, and the points where two rows' curves cross — the set of valid rows and their order do not
change, so each edge is one row's curve. That lets :mod:`.vectorized` compute a candidate's largest
excursion in closed form (a quadratic's or hyperbola's maximum on an interval) instead of on a grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.models import force_length, hill_force_normalized


@dataclass(frozen=True, eq=False)
class BandPieces:
    """Piecewise description of a band.

    Attributes
    ----------
    kind : str
        ``"force_length"`` (rows: k1, k2, k3) or ``"force_velocity"`` (rows: a_rel, b_rel).
    coefficients : numpy.ndarray
        One row of model constants per literature row, shape (R, 3) or (R, 2).
    start, stop : numpy.ndarray
        Ends of the pieces [L/Lo or V/VLo], shape (S,).
    upper, lower : numpy.ndarray
        Index into ``coefficients`` of the row forming each edge on each piece, shape (S,).
    """

    kind: str
    coefficients: np.ndarray
    start: np.ndarray
    stop: np.ndarray
    upper: np.ndarray
    lower: np.ndarray

    def edge(self, rows: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Force of rows ``rows`` at ``x`` (elementwise)."""
        c = self.coefficients[rows]
        if self.kind == "force_length":
            return force_length(x, c[:, 0], c[:, 1], c[:, 2])
        return hill_force_normalized(x, c[:, 0], c[:, 1])


def _quadratic_crossings(ci, cj):
    d = np.asarray(ci) - np.asarray(cj)
    if np.allclose(d, 0):
        return []
    return [r.real for r in np.roots(d) if abs(r.imag) < 1e-12]


def _hill_crossings(ri, rj):
    # c_i/(v+b_i) - a_i = c_j/(v+b_j) - a_j  <=>  c_i(v+b_j) - c_j(v+b_i) = (a_i - a_j)(v+b_i)(v+b_j)
    (ai, bi), (aj, bj) = ri, rj
    ci, cj = bi * (1 + ai), bj * (1 + aj)
    da = ai - aj
    poly = np.array([da, da * (bi + bj) - (ci - cj), da * bi * bj - (ci * bj - cj * bi)])
    if np.allclose(poly, 0):
        return []
    return [r.real for r in np.roots(np.trim_zeros(poly, "f")) if abs(r.imag) < 1e-12]


def _pieces(kind, coefficients, valid_lo, valid_hi, lo, hi, crossings):
    points = {lo, hi}
    points.update(v for v in np.concatenate([valid_lo, valid_hi]) if lo < v < hi)
    n = len(coefficients)
    for i in range(n):
        for j in range(i + 1, n):
            points.update(x for x in crossings(coefficients[i], coefficients[j]) if lo + 1e-9 < x < hi - 1e-9)
    xs = np.array(sorted(points))
    start, stop, upper, lower = [], [], [], []
    probe = BandPieces(kind, coefficients, xs, xs, np.zeros(0, int), np.zeros(0, int))
    for a, b in zip(xs[:-1], xs[1:]):
        if b - a < 1e-12:
            continue
        m = 0.5 * (a + b)
        valid = np.flatnonzero((valid_lo <= m) & (valid_hi >= m))
        if valid.size == 0:
            continue
        values = probe.edge(valid, np.full(valid.size, m))
        start.append(a)
        stop.append(b)
        upper.append(valid[np.argmax(values)])
        lower.append(valid[np.argmin(values)])
    return BandPieces(kind, coefficients, np.array(start), np.array(stop),
                      np.array(upper, dtype=int), np.array(lower, dtype=int))


def force_length_pieces(rows, length_range) -> BandPieces:
    """Pieces of the force-length band of Table 1 ``rows`` over ``length_range`` [L/Lo]."""
    rows = [r for r in rows if r.table == 1]
    k = np.array([[r.parameters[p] for p in ("k1", "k2", "k3")] for r in rows], dtype=float)
    vlo = np.array([r.length_range[0] if r.length_range else -np.inf for r in rows])
    vhi = np.array([r.length_range[1] if r.length_range else np.inf for r in rows])
    return _pieces("force_length", k, vlo, vhi, float(length_range[0]), float(length_range[1]),
                   _quadratic_crossings)


def force_velocity_pieces(rows, velocity_max) -> BandPieces:
    """Pieces of the concentric force-velocity band of Table 2 ``rows`` over ``0 <= v <= velocity_max``."""
    rows = [r for r in rows if r.table == 2]
    ab = np.array([[r.parameters["a_rel"], r.parameters["b_rel"]] for r in rows], dtype=float)
    inf = np.full(len(rows), np.inf)
    return _pieces("force_velocity", ab, -inf, inf, 0.0, float(velocity_max), _hill_crossings)
