"""Klute's damper finding on a campaign of variants, judged under both VLo normalizations.

Klute, Czerniecki & Hannaford (2002) add a hydraulic damper to a McKibben muscle to bring its
force-velocity curve closer to Hill's. Whether a variant is "closer" depends on what V is divided
by: against each variant's *own* VLo (its fitted Hill V0) every curve ends at ``v = 1`` whatever its
speed, while against one stated *target* VLo (a design requirement, as Klute et al. compare) a slow
variant's curve ends early and a fast one's runs past ``v = 1``. Both are kept here, measured: the
largest excursion above the force-velocity band [FLo] and how much of ``0 <= v <= 1`` the measured
samples cover (what a variant does not reach is not assessed).
"""

from __future__ import annotations

from dataclasses import dataclass

from actuator_design.domain.presentation import Line, Reporting, Table
from actuator_design.formatting import fmt

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class VariantExcursion:
    """One variant under one normalization.

    Attributes
    ----------
    variant : str
        Candidate name.
    v_lo_mm_s : float or None
        VLo [mm/s] the samples were divided by.
    excursion : float or None
        Largest excursion above the force-velocity band [FLo] over the covered velocities.
    passed : bool or None
        The band-excursion criterion's result.
    coverage : float or None
        Fraction of ``0 <= V/VLo <= 1`` the samples cover.
    """

    variant: str
    v_lo_mm_s: float | None
    excursion: float | None
    passed: bool | None
    coverage: float | None

    def to_dict(self) -> dict:
        return {"variant": self.variant, "v_lo_mm_s": self.v_lo_mm_s, "excursion": self.excursion,
                "passed": self.passed, "coverage": self.coverage}


@dataclass(frozen=True, repr=False)
class DamperFinding(Reporting):
    """The variants' force-velocity excursions against their own VLo and against one target VLo.

    Attributes
    ----------
    target_v_lo_mm_s : float
        The stated target VLo [mm/s].
    own, target : tuple of VariantExcursion
        Per variant, in campaign order: VLo = its fitted Hill V0, and VLo = the target.
    """

    target_v_lo_mm_s: float
    own: tuple
    target: tuple

    def __repr__(self) -> str:
        pairs = ", ".join(f"{o.variant}: {fmt(o.excursion)} / {fmt(t.excursion)} FLo"
                          for o, t in zip(self.own, self.target))
        return f"<DamperFinding own VLo / target {fmt(self.target_v_lo_mm_s)} mm/s: {pairs}>"

    def to_dict(self) -> dict:
        return {"schema_version": SCHEMA_VERSION, "kind": "damper_finding",
                "target_v_lo_mm_s": self.target_v_lo_mm_s,
                "own_v_lo": [v.to_dict() for v in self.own], "target_v_lo": [v.to_dict() for v in self.target]}

    def _verdict(self, rows) -> str:
        first, last = rows[0], rows[-1]
        if first.excursion is None or last.excursion is None:
            return "not assessed"
        return "reduces" if last.excursion < first.excursion else "does not reduce"

    def presentation(self) -> tuple:
        """A table of both normalizations and one line per normalization saying what the damper does."""
        rows = tuple((o.variant, fmt(o.v_lo_mm_s), fmt(o.excursion), fmt(o.coverage), fmt(t.excursion),
                      fmt(t.coverage)) for o, t in zip(self.own, self.target))
        target = fmt(self.target_v_lo_mm_s)
        own, common = self.own, self.target
        return (Table("Klute's damper finding: largest excursion above the force-velocity band",
                      ("variant", "own VLo [mm/s]", "excursion [FLo]", "coverage", f"at VLo {target} mm/s [FLo]",
                       "coverage"), rows),
                Line(f"against each variant's own VLo (its fitted Hill V0): {own[0].variant} {fmt(own[0].excursion)}, "
                     f"{own[-1].variant} {fmt(own[-1].excursion)} FLo; the latter {self._verdict(own)} the "
                     "largest excursion"),
                Line(f"against the common target VLo = {target} mm/s: {common[0].variant} {fmt(common[0].excursion)}, "
                     f"{common[-1].variant} {fmt(common[-1].excursion)} FLo; the latter {self._verdict(common)} it "
                     "(velocities a variant does not reach are not assessed)"))

    def to_frame(self):
        """One row per variant and normalization: ``variant``, ``normalization``, ``v_lo_mm_s``, ``excursion``,
        ``passed``, ``coverage``."""
        import pandas as pd

        rows = [{"normalization": name, **v.to_dict()} for name, group in (("own", self.own), ("target", self.target))
                for v in group]
        return pd.DataFrame(rows, columns=["variant", "normalization", "v_lo_mm_s", "excursion", "passed", "coverage"])

    def plot(self, ax=None):
        """Grouped bars of the largest excursion per variant under both normalizations.

        Returns
        -------
        matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt
        import numpy as np

        ax = ax if ax is not None else plt.subplots()[1]
        x = np.arange(len(self.own))
        for shift, group, label in ((-0.2, self.own, "own VLo (fitted V0)"),
                                    (0.2, self.target, f"target VLo {fmt(self.target_v_lo_mm_s)} mm/s")):
            ax.bar(x + shift, [np.nan if v.excursion is None else v.excursion for v in group], 0.4, label=label)
        ax.set_xticks(x, [v.variant for v in self.own])
        ax.set_ylabel("largest excursion above the band [FLo]")
        ax.legend()
        return ax


def variant_excursion(variant: str, score: dict, v_lo_mm_s: float | None) -> VariantExcursion:
    """The band excursion and coverage of one variant from its score dict (:meth:`Score.to_dict`)."""
    criteria = {c["name"]: c for c in score["criteria"]}
    excursion = criteria.get("force_velocity.band.excursion") or {}
    coverage = criteria.get("force_velocity.band.coverage") or {}
    return VariantExcursion(variant, v_lo_mm_s, excursion.get("value"), excursion.get("passed"), coverage.get("value"))


__all__ = ["DamperFinding", "VariantExcursion", "variant_excursion"]
