"""What an :class:`~actuator_design.domain.envelope.Envelope` shows: its bounds against the printed
ones, the operating range, the eccentric side, the band at Lo and the erratum."""

from __future__ import annotations

from actuator_design.domain.presentation import Line, Table
from actuator_design.formatting import fmt


def envelope_items(envelope) -> tuple:
    """The presentation items of an envelope."""
    rows = tuple((p, envelope.equations.get(p, "—"), fmt(lo), fmt(hi),
                  " … ".join(envelope.printed_bounds.get(p, ("—", "—"))))
                 for p, (lo, hi) in envelope.bounds.items())
    items: list = [Line(f"Envelope {envelope.name}: {envelope.title}"),
                   Table("Parameter bounds", ("parameter", "eq", "min", "max", "printed"), rows)]
    items.append(Line(f"valid for {fmt(envelope.length_range[0])} <= L/Lo <= {fmt(envelope.length_range[1])} and "
                      f"|V/VLo| <= {fmt(envelope.velocity_abs_max)}; eccentric asymptote "
                      f"{fmt(envelope.eccentric_asymptote)} FLo (literature {fmt(envelope.eccentric_range[0])}–"
                      f"{fmt(envelope.eccentric_range[1])})"))
    band = envelope.force_length_band
    if band is not None:
        lo, hi = band.at(1.0)
        items.append(Line(f"force-length band at L/Lo = 1: {fmt(float(lo))}–{fmt(float(hi))} FLo "
                          f"({len(envelope.force_length_rows)} Table 1 rows)"))
    if envelope.erratum:
        items.append(Line(f"Erratum: {envelope.erratum}", "note"))
    items.extend(Line(f"note: {n}", "note") for n in envelope.notes)
    return tuple(items)


def envelope_frame(envelope):
    """One row per bounded parameter: ``parameter``, ``equation``, ``min``, ``max``, printed bounds."""
    import pandas as pd

    rows = [{"parameter": p, "equation": envelope.equations.get(p), "min": lo, "max": hi,
             "printed_min": envelope.printed_bounds.get(p, (None, None))[0],
             "printed_max": envelope.printed_bounds.get(p, (None, None))[1]}
            for p, (lo, hi) in envelope.bounds.items()]
    return pd.DataFrame(rows, columns=["parameter", "equation", "min", "max", "printed_min", "printed_max"])


__all__ = ["envelope_frame", "envelope_items"]
