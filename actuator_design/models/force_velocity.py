"""Force-velocity laws: Hill's hyperbola (Klute et al. 2002, eq 2; Hill 1938) and its eccentric branch.

Sign convention: shortening (concentric) velocity is positive, lengthening (eccentric) negative.

The eccentric branch
--------------------
For lengthening (``v < 0``) Klute et al. use an "inverted Hill" curve that rises from the
isometric force towards an asymptote ``f_asym`` (1.3 FLo in their envelope; 1.2 to 1.8 in the
literature they cite). We use the rectangular hyperbola

.. math:: f(v) = f_{asym} - (f_{asym} - 1)\\,\\frac{b_e}{b_e - v}, \\qquad v \\le 0,

which is 1 at ``v = 0``, rises monotonically with lengthening speed ``-v`` and tends to
``f_asym`` as ``v -> -inf``. Its slope at ``v = 0`` is ``-(f_asym - 1)/b_e``; the concentric
slope of the normalized Hill law there is ``-(1 + a')/b'``. We fix ``b_e`` through the
*slope ratio* ``s`` = eccentric slope / concentric slope at ``v = 0``:

.. math:: b_e = \\frac{(f_{asym} - 1)\\, b'}{s\\,(1 + a')}.

The default ``s = 2`` is the "slope factor" of van Soest & Bobbert (1993); ``s = 1`` makes the
curve continuously differentiable at ``v = 0``. The curve is continuous at ``v = 0`` for every ``s``.
"""

from __future__ import annotations

import numpy as np

DEFAULT_SLOPE_RATIO = 2.0


def hill_force(V, F0, a, b):
    """Muscle force from Hill's equation, Klute et al. (2002) eq (2), physical units.

    .. math:: (F + a)(V + b) = (F_0 + a)\\, b \\;\\Rightarrow\\; F = \\frac{(F_0 + a)\\, b}{V + b} - a

    Parameters
    ----------
    V : array_like
        Shortening velocity [length/s], positive for shortening; valid for ``V > -b``.
    F0 : float or array_like
        Isometric force at the current length, ``F_L`` of eq (1) [force].
    a : float or array_like
        Hill's force constant [same force unit as ``F0``].
    b : float or array_like
        Hill's velocity constant [same velocity unit as ``V``].

    Returns
    -------
    numpy.ndarray
        Force [force unit of ``F0``]; equals ``F0`` at ``V = 0`` and 0 at ``V = b F0 / a``.

    References
    ----------
    Hill (1938), Proc. R. Soc. Lond. B 126:136-195. Klute et al. (2002), eq (2).
    """
    V = np.asarray(V, dtype=float)
    F0 = np.asarray(F0, dtype=float)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return (F0 * b - a * V) / (V + b)


def hill_velocity(F, F0, a, b):
    """Shortening velocity at force ``F`` (the inverse of :func:`hill_force`).

    Parameters
    ----------
    F : array_like
        Force [force unit], ``0 <= F <= F0`` for concentric contractions.
    F0, a, b : float or array_like
        As in :func:`hill_force`.

    Returns
    -------
    numpy.ndarray
        ``V = b (F0 - F) / (F + a)`` [velocity unit of ``b``].
    """
    F = np.asarray(F, dtype=float)
    return np.asarray(b, dtype=float) * (np.asarray(F0, dtype=float) - F) / (F + np.asarray(a, dtype=float))


def unloaded_velocity(F0, a, b):
    """Unloaded (maximal) shortening velocity ``V0 = b F0 / a`` of Hill's law.

    Parameters
    ----------
    F0 : float or array_like
        Isometric force [force].
    a : float or array_like
        Hill's force constant [force].
    b : float or array_like
        Hill's velocity constant [length/s].

    Returns
    -------
    numpy.ndarray
        ``V0`` [length/s].
    """
    return np.asarray(b, dtype=float) * np.asarray(F0, dtype=float) / np.asarray(a, dtype=float)


def hill_force_normalized(v, a_rel, b_rel):
    """Normalized Hill law at ``Lo``: ``f(v) = b'(1 + a')/(v + b') - a' = (b' - a' v)/(v + b')``.

    The second form is evaluated (no cancellation as ``a', b'`` grow towards the linear limit
    ``f = 1 - (a'/b') v``).

    Parameters
    ----------
    v : array_like
        Normalized shortening velocity ``V/VLo`` [dimensionless], positive for shortening.
    a_rel : float or array_like
        ``a' = a/FLo`` [dimensionless] (Table 2, eq 3d).
    b_rel : float or array_like
        ``b' = b/VLo`` [dimensionless] (Table 2, eq 3e).

    Returns
    -------
    numpy.ndarray
        ``F/FLo`` [dimensionless]: 1 at ``v = 0``, 0 at ``v = b'/a'``, decreasing and convex for
        ``v > -b'``.

    References
    ----------
    Klute et al. (2002), eq (2) divided by ``FLo`` and ``VLo``.
    """
    v = np.asarray(v, dtype=float)
    a_rel = np.asarray(a_rel, dtype=float)
    b_rel = np.asarray(b_rel, dtype=float)
    return (b_rel - a_rel * v) / (v + b_rel)


def eccentric_shape_constant(a_rel, b_rel, asymptote, slope_ratio=DEFAULT_SLOPE_RATIO):
    """Velocity constant ``b_e`` of the eccentric hyperbola (see the module docstring).

    Parameters
    ----------
    a_rel, b_rel : float or array_like
        Concentric Hill constants ``a/FLo`` and ``b/VLo`` [dimensionless].
    asymptote : float or array_like
        Eccentric asymptote ``f_asym`` [F/FLo], > 1.
    slope_ratio : float or array_like
        Eccentric over concentric slope at ``v = 0`` [dimensionless], > 0.

    Returns
    -------
    numpy.ndarray
        ``b_e = (f_asym - 1) b' / (s (1 + a'))`` [V/VLo].
    """
    a_rel = np.asarray(a_rel, dtype=float)
    b_rel = np.asarray(b_rel, dtype=float)
    return (np.asarray(asymptote, dtype=float) - 1.0) * b_rel / (np.asarray(slope_ratio, dtype=float) * (1.0 + a_rel))


def eccentric_force(v, a_rel, b_rel, asymptote=1.3, slope_ratio=DEFAULT_SLOPE_RATIO):
    """Normalized eccentric ("inverted Hill") force for lengthening, ``v <= 0``.

    Parameters
    ----------
    v : array_like
        Normalized velocity [V/VLo]; meaningful for ``v <= 0`` (lengthening).
    a_rel, b_rel : float or array_like
        Concentric Hill constants; they set the slope the branch joins at ``v = 0``.
    asymptote : float or array_like
        Force approached as ``v -> -inf`` [F/FLo]; Klute et al. (2002) use 1.3 (Hatze 1981; Winters &
        Stark 1985; Joyce, Rack & Westbury 1969), with 1.2 (Hof & Van den Berg 1981) to 1.8
        (Lehman 1990) in the literature.
    slope_ratio : float or array_like
        Eccentric slope over concentric slope at ``v = 0`` (default 2, van Soest & Bobbert 1993).

    Returns
    -------
    numpy.ndarray
        ``f = f_asym - (f_asym - 1) b_e / (b_e - v)`` [F/FLo].
    """
    v = np.asarray(v, dtype=float)
    asymptote = np.asarray(asymptote, dtype=float)
    b_e = eccentric_shape_constant(a_rel, b_rel, asymptote, slope_ratio)
    return asymptote - (asymptote - 1.0) * b_e / (b_e - v)


def force_velocity(v, a_rel, b_rel, asymptote=1.3, slope_ratio=DEFAULT_SLOPE_RATIO):
    """Normalized force over the whole velocity range: Hill for ``v >= 0``, eccentric for ``v < 0``.

    Parameters
    ----------
    v : array_like
        Normalized velocity [V/VLo], shortening positive.
    a_rel, b_rel, asymptote, slope_ratio
        See :func:`hill_force_normalized` and :func:`eccentric_force`.

    Returns
    -------
    numpy.ndarray
        ``F/FLo`` [dimensionless], continuous at ``v = 0`` where it equals 1.
    """
    v = np.asarray(v, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        concentric = hill_force_normalized(np.maximum(v, 0.0), a_rel, b_rel)
        eccentric = eccentric_force(np.minimum(v, 0.0), a_rel, b_rel, asymptote, slope_ratio)
    return np.where(v >= 0.0, concentric, eccentric)


def power_normalized(v, a_rel, b_rel):
    """Normalized mechanical power of the concentric Hill law, ``p = f(v) v`` [FLo VLo].

    Parameters
    ----------
    v : array_like
        Normalized shortening velocity [V/VLo], ``v >= 0``.
    a_rel, b_rel : float or array_like
        Hill constants [dimensionless].

    Returns
    -------
    numpy.ndarray
        ``P/(FLo VLo)`` [dimensionless].
    """
    v = np.asarray(v, dtype=float)
    return hill_force_normalized(v, a_rel, b_rel) * v
