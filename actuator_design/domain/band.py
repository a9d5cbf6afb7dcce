"""Curve bands: the pointwise minimum and maximum of literature curves, and which row forms each edge.

A box of parameters is not a band of curves (README, "A box is not a band"): every corner of the eq (3) box is
"admissible", yet at ``L/Lo = 1`` the box admits forces from −18.5 to 20.2 FLo, while the literature
curves themselves span 0.84–1.02. The band is built at each abscissa from the rows *valid there*
(Table 1 footnotes 1–4 give each row its own length range), so an extrapolated parabola never
widens it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from actuator_design.domain.literature import LiteratureRow
from actuator_design.models import force_length, hill_force_normalized


@dataclass(frozen=True)
class CurveBand:
    """Pointwise envelope of a set of literature curves.

    Attributes
    ----------
    kind : str
        ``"force_length"`` (abscissa L/Lo) or ``"force_velocity"`` (abscissa V/VLo, concentric).
    x : numpy.ndarray
        Abscissae [L/Lo or V/VLo].
    lower, upper : numpy.ndarray
        Band edges [F/FLo]; ``nan`` where no selected row is valid.
    lower_row, upper_row : tuple of str
        Id of the row forming each edge at each abscissa (``""`` where none).
    n_valid : numpy.ndarray
        Number of rows valid at each abscissa.
    row_ids : tuple of str
        The rows the band was built from.
    """

    kind: str
    x: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    lower_row: tuple[str, ...]
    upper_row: tuple[str, ...]
    n_valid: np.ndarray
    row_ids: tuple[str, ...]

    def at(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Band edges at ``x`` by linear interpolation on the band grid (nan outside it)."""
        x = np.asarray(x, dtype=float)
        lo = np.interp(x, self.x, self.lower, left=np.nan, right=np.nan)
        hi = np.interp(x, self.x, self.upper, left=np.nan, right=np.nan)
        return lo, hi

    def edge_segments(self) -> dict[str, list[dict]]:
        """Which row forms each edge over which interval: ``{"lower": [...], "upper": [...]}``.

        Each entry is ``{"row": id, "from": x0, "to": x1}``, contiguous runs of the same row.
        """
        out = {}
        for name, rows in (("lower", self.lower_row), ("upper", self.upper_row)):
            runs: list[dict] = []
            for xi, row in zip(self.x, rows):
                if not row:
                    continue
                if runs and runs[-1]["row"] == row:
                    runs[-1]["to"] = float(xi)
                else:
                    runs.append({"row": row, "from": float(xi), "to": float(xi)})
            out[name] = runs
        return out

    def to_dict(self, *, samples: int | None = 11) -> dict:
        """JSON-ready summary: edge rows and the band at ``samples`` evenly spaced abscissae."""
        out = {"kind": self.kind, "rows": list(self.row_ids), "edges": self.edge_segments(),
               "range": [float(self.x[0]), float(self.x[-1])]}
        if samples:
            xs = np.linspace(self.x[0], self.x[-1], samples)
            lo, hi = self.at(xs)
            out["samples"] = [{"x": round(float(a), 6), "lower": _num(b), "upper": _num(c)}
                              for a, b, c in zip(xs, lo, hi)]
        return out


def _num(value: float) -> float | None:
    return None if not np.isfinite(value) else round(float(value), 6)


def _edges(curves: np.ndarray, valid: np.ndarray, ids: Sequence[str]):
    masked_lo = np.where(valid, curves, np.inf)
    masked_hi = np.where(valid, curves, -np.inf)
    any_valid = valid.any(axis=0)
    i_lo = masked_lo.argmin(axis=0)
    i_hi = masked_hi.argmax(axis=0)
    cols = np.arange(curves.shape[1])
    lower = np.where(any_valid, curves[i_lo, cols], np.nan)
    upper = np.where(any_valid, curves[i_hi, cols], np.nan)
    lower_row = tuple(ids[i] if ok else "" for i, ok in zip(i_lo, any_valid))
    upper_row = tuple(ids[i] if ok else "" for i, ok in zip(i_hi, any_valid))
    return lower, upper, lower_row, upper_row, valid.sum(axis=0)


def force_length_band(rows: Sequence[LiteratureRow], length_range: tuple[float, float],
                      points: int = 501) -> CurveBand:
    """Band of the eq (1) curves of Table 1 rows over ``length_range``.

    Parameters
    ----------
    rows : sequence of LiteratureRow
        Table 1 rows; each contributes only inside its own ``length_range`` (the whole range when it
        has none, e.g. the Woittiez et al. 1984 model row).
    length_range : (float, float)
        Abscissa range [L/Lo], e.g. the envelope's operating range (0.7, 1.2).
    points : int
        Grid size.

    Returns
    -------
    CurveBand
    """
    rows = [r for r in rows if r.table == 1]
    x = np.linspace(length_range[0], length_range[1], points)
    if not rows:
        raise ValueError("a force-length band needs at least one Table 1 row")
    k = np.array([[r.parameters["k1"], r.parameters["k2"], r.parameters["k3"]] for r in rows])
    curves = force_length(x[None, :], k[:, :1], k[:, 1:2], k[:, 2:3])
    lo = np.array([r.length_range[0] if r.length_range else -np.inf for r in rows])[:, None]
    hi = np.array([r.length_range[1] if r.length_range else np.inf for r in rows])[:, None]
    tol = 1e-12
    valid = (x[None, :] >= lo - tol) & (x[None, :] <= hi + tol)
    ids = [r.id for r in rows]
    lower, upper, lower_row, upper_row, n_valid = _edges(curves, valid, ids)
    return CurveBand("force_length", x, lower, upper, lower_row, upper_row, n_valid, tuple(ids))


def force_velocity_band(rows: Sequence[LiteratureRow], velocity_max: float = 1.0,
                        points: int = 501) -> CurveBand:
    """Band of the normalized Hill curves of Table 2 rows over ``0 <= v <= velocity_max``.

    Parameters
    ----------
    rows : sequence of LiteratureRow
        Table 2 rows (``a_rel``, ``b_rel``); all are used over the whole concentric range.
    velocity_max : float
        Upper end of the concentric range [V/VLo].
    points : int
        Grid size.

    Returns
    -------
    CurveBand
    """
    rows = [r for r in rows if r.table == 2]
    if not rows:
        raise ValueError("a force-velocity band needs at least one Table 2 row")
    x = np.linspace(0.0, velocity_max, points)
    ab = np.array([[r.parameters["a_rel"], r.parameters["b_rel"]] for r in rows])
    curves = hill_force_normalized(x[None, :], ab[:, :1], ab[:, 1:2])
    valid = np.ones_like(curves, dtype=bool)
    ids = [r.id for r in rows]
    lower, upper, lower_row, upper_row, n_valid = _edges(curves, valid, ids)
    return CurveBand("force_velocity", x, lower, upper, lower_row, upper_row, n_valid, tuple(ids))
