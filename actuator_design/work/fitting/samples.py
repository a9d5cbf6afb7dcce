"""Validation of sample arrays handed to the fits (shape, finiteness, weights)."""

from __future__ import annotations

import math

import numpy as np

from actuator_design.errors import ValidationError


def as_samples(names: tuple[str, ...], arrays: tuple, weights=None, *, source=None, check_finite: bool = True):
    """Convert sample arrays to 1-D float arrays of one length and check them.

    Parameters
    ----------
    names : tuple of str
        Names of the arrays (``"length"``, ``"force"``), used in messages.
    arrays : tuple of array_like
        The samples, one array per name.
    weights : array_like, optional
        Non-negative finite weights, one per sample. None means all ones.
    source : str, optional
        The file the samples came from, named in errors.
    check_finite : bool
        Check the sample arrays for NaN/inf here (default). False leaves it to a caller whose own
        pass over the data finds non-finite values (a NaN or inf makes the minimum or maximum
        non-finite) and then calls :func:`check_finite_samples` for the message; weights are always checked.

    Returns
    -------
    tuple
        ``(arrays..., weights)`` as float arrays; ``weights`` stays None when not given.

    Raises
    ------
    ValidationError
        Non-numeric, not 1-D, unequal lengths, NaN/inf, negative weights, all-zero weights.
    """
    out = []
    for name, values in zip(names, arrays):
        try:
            array = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise ValidationError(f"{name} samples are not numeric", source=source) from None
        if array.ndim != 1:
            array = array.reshape(-1) if array.ndim == 0 else array
            if array.ndim != 1:
                raise ValidationError(f"{name} samples must be 1-D, got shape {array.shape}", source=source)
        if check_finite:
            check_finite_samples(name, array, source=source)
        out.append(array)
    sizes = {a.size for a in out}
    if len(sizes) != 1:
        detail = ", ".join(f"{n}={a.size}" for n, a in zip(names, out))
        raise ValidationError(f"sample arrays differ in length ({detail}); give one value per sample",
                              source=source)
    if weights is not None:
        (w,) = as_samples(("weights",), (weights,), source=source)[:1]
        if w.size != out[0].size:
            raise ValidationError(f"weights has {w.size} values for {out[0].size} samples", source=source)
        if (w < 0).any():
            raise ValidationError(f"weights must be >= 0, got {w.min():g}", source=source)
        if not (w > 0).any():
            raise ValidationError("all weights are zero; nothing to fit", source=source)
        weights = w
    return (*out, weights)


def check_finite_samples(name: str, array: np.ndarray, *, source=None) -> None:
    """Raise a ValidationError naming the count and first position of NaN/inf values in ``array``."""
    bad = ~np.isfinite(array)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        raise ValidationError(f"{name} has {int(bad.sum())} NaN/inf value(s), first at sample {first} "
                              f"({array[first]}); drop or repair those samples", source=source)


def positive_or_none(value, name: str, source=None) -> float | None:
    """Check an optional scale (Lo, FLo, F0, VLo): None stays None, else a positive finite float.

    Raises
    ------
    ValidationError
        ``value`` is not a number, not finite, or not positive.
    """
    if value is None:
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValidationError(f"{name} must be a number, got {value!r}", source=source) from None
    if not math.isfinite(number) or number <= 0:
        raise ValidationError(f"{name} must be positive and finite, got {number:g}", source=source)
    return number
