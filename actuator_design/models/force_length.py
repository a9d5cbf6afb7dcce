"""Isometric force-length law at maximal activation (Klute et al. 2002, eq 1; Bahler 1968)."""

from __future__ import annotations

import numpy as np


def force_length(l, k1, k2, k3):
    """Normalized isometric force at normalized length, Klute et al. (2002) eq (1).

    .. math:: F_L / F_{L,o} = k_1 (L/L_o)^2 + k_2 (L/L_o) + k_3

    Parameters
    ----------
    l : array_like
        Normalized contractile-element length ``L/Lo`` [dimensionless].
    k1, k2, k3 : float or array_like
        Empirical constants [dimensionless]; broadcast against ``l`` so that one call can evaluate
        many parameter sets (shape ``(N, 1)`` against ``l`` of shape ``(M,)`` gives ``(N, M)``).

    Returns
    -------
    numpy.ndarray
        ``F_L/F_Lo`` [dimensionless]. No clipping: the parabola goes negative outside the range
        where the row it came from is valid, which callers must respect.

    References
    ----------
    Klute, Czerniecki & Hannaford (2002), Int. J. Robotics Research 21(4):295-309, eq (1), Table 1.
    Bahler (1968), IEEE Trans. Biomed. Eng. 15(4):249-257.
    """
    l = np.asarray(l, dtype=float)
    return (np.asarray(k1, dtype=float) * l + np.asarray(k2, dtype=float)) * l + np.asarray(k3, dtype=float)


def force_length_vertex(k1, k2, k3):
    """Length and force at the vertex of the eq (1) parabola.

    Parameters
    ----------
    k1, k2, k3 : float or array_like
        Constants of eq (1) [dimensionless]; ``k1 < 0`` for the concave (muscle-like) case.

    Returns
    -------
    l_peak : numpy.ndarray
        ``-k2 / (2 k1)`` [L/Lo]; ``nan`` where ``k1 == 0``.
    f_peak : numpy.ndarray
        ``k3 - k2**2 / (4 k1)`` [F/FLo]; a maximum only where ``k1 < 0``.
    """
    k1 = np.asarray(k1, dtype=float)
    k2 = np.asarray(k2, dtype=float)
    k3 = np.asarray(k3, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        l_peak = np.where(k1 != 0, -k2 / (2.0 * k1), np.nan)
        f_peak = np.where(k1 != 0, k3 - k2 * k2 / (4.0 * k1), np.nan)
    return l_peak, f_peak
