"""The result of a batch study: every recording's extraction and every group's pooled fit and score.

The tidy table (:meth:`StudyResult.to_frame`) has one row per recording (``level = "file"``), per
extracted point (``"trial"``) and per group and part (``"group"``, ``part`` ``force_length`` or
``force_velocity``); SI units stand in the column names. The ranking
(:meth:`StudyResult.ranking`) orders the groups by score (Klute et al. 2002: the envelope's verdict
and 0-100 score of each actuator at each condition).
"""

from __future__ import annotations

from dataclasses import dataclass

from actuator_design.domain.presentation import Line, Reporting, Table

SCHEMA_VERSION = 1
_VERDICT_ORDER = {"pass": 0, "incomplete": 1, "fail": 2}
#: The verdict column of a group no score was reached for (no recording gave points, or its fit failed);
#: ``None`` in the data (``to_dict``, ``ranking``), its error beside it.
NOT_ASSESSED = "not assessed"
#: Columns of the tidy table, in order (units in brackets, SI).
COLUMNS = ("level", "actuator", "condition", "label", "file", "sha256", "status", "error", "cached",
           "seconds [s]", "trial", "protocol", "role", "part", "n", "length [m]", "force [N]",
           "velocity [m/s]", "k1", "k2", "k3", "lo [m]", "f0 [N]", "a_rel", "b_rel", "v0 [m/s]", "rms [N]",
           "r2", "verdict", "score", "rank")


#: Columns of the fitted-constants table of :meth:`StudyResult.presentation`.
CONSTANT_COLUMNS = ("rank", "actuator", "condition", "Lo [mm]", "FLo [N]", "k1", "k2", "k3", "a_rel", "b_rel",
                    "V0 [mm/s]", "points FL / FV")


def _constants_row(rank, group) -> tuple:
    """One row of the constants table: Lo, FLo and eq (1) of the force-length fit, Hill's constants
    and V0 of the force-velocity fit ("—" for a part not fitted)."""
    def num(value, spec):
        return "—" if value is None else format(value, spec)

    fl, fv = group.fit.force_length, group.fit.force_velocity
    hill = fv.refined if fv is not None else None
    return (str(rank) if rank else "—", group.actuator, group.condition or "—",
            num(fl.lo_m * 1e3 if fl else None, ".4g"), num(fl.f0_n if fl else None, ".4g"),
            *(num(getattr(fl, k) if fl else None, ".3f") for k in ("k1", "k2", "k3")),
            num(hill.a_rel if hill else None, ".3f"), num(hill.b_rel if hill else None, ".3f"),
            num(hill.v0_m_s * 1e3 if hill else None, ".4g"),
            f"{fl.quality.n if fl else 0} / {fv.quality.n if fv else 0}")


def _failed_criteria(score) -> str:
    """The names of a group's failed criteria, the reason behind a "fail" (empty without a score)."""
    return ", ".join(c.name for c in score.failures) if score is not None else ""


@dataclass(frozen=True)
class GroupResult:
    """One actuator at one condition: the pooled fit of its recordings and its score.

    Attributes
    ----------
    actuator, condition : str
    files : int
        Recordings pooled (those whose extraction succeeded).
    fit : FitReport or None
        The pooled fit (None when it failed).
    score : Score or None
        The fit's candidate scored against the envelope.
    error : str or None
        Why the group has no fit.
    """

    actuator: str
    condition: str
    files: int
    fit: object = None
    score: object = None
    error: str | None = None

    @property
    def name(self) -> str:
        """``actuator @ condition`` (the actuator alone without a condition)."""
        return f"{self.actuator} @ {self.condition}" if self.condition else self.actuator

    def sort_key(self):
        """Best first: highest score, then verdict, failures of the fit last."""
        if self.score is None:
            return (1, 0.0, 3)
        return (0, -self.score.score, _VERDICT_ORDER.get(self.score.verdict, 3))

    def part_rows(self, rank: int | None) -> list[dict]:
        """One table row per part of the pooled fit (or one ``failed`` row)."""
        base = {"level": "group", "actuator": self.actuator, "condition": self.condition, "n": self.files,
                "rank": rank}
        if self.fit is None:
            return [dict(base, status="failed", error=self.error)]
        verdict = self.score.verdict if self.score is not None else None
        value = float(self.score.score) if self.score is not None else None
        rows = []
        fl, fv = self.fit.force_length, self.fit.force_velocity
        rows.append(dict(base, part="force_length", status="ok" if fl else "not fitted", verdict=verdict, score=value,
                         **({} if fl is None else {"n": fl.quality.n, "k1": fl.k1, "k2": fl.k2, "k3": fl.k3,
                                                   "lo [m]": fl.lo_m, "f0 [N]": fl.f0_n, "rms [N]": fl.quality.rms_n,
                                                   "r2": fl.quality.r2})))
        hill = fv.refined if fv is not None else None
        rows.append(dict(base, part="force_velocity", status="ok" if fv else "not fitted", verdict=verdict,
                         score=value,
                         **({} if hill is None else {"n": fv.quality.n, "a_rel": hill.a_rel, "b_rel": hill.b_rel,
                                                     "f0 [N]": hill.f0_n, "v0 [m/s]": hill.v0_m_s,
                                                     "rms [N]": hill.rms_n, "r2": fv.quality.r2})))
        return rows


def _file_rows(record: dict) -> list[dict]:
    entry = record["entry"]
    base = {"actuator": entry["actuator"], "condition": entry["condition"], "label": entry["trial"],
            "file": entry["file"], "sha256": record["sha256"]}
    rows = [dict(base, level="file", status=record["status"], error=record["error"],
                 cached=bool(record.get("cached")), n=len(record["points"]), **{"seconds [s]": record["seconds"]})]
    for point in record["points"]:
        rows.append(dict(base, level="trial", status="ok", trial=str(point["trial"]), protocol=point["protocol"],
                         role=point["role"], error="; ".join(point["warnings"]) or None,
                         **{"length [m]": point["length_m"], "force [N]": point["force_n"],
                            "velocity [m/s]": point["velocity_m_s"]}))
    return rows


@dataclass(frozen=True)
class StudyResult(Reporting):
    """A batch study's outcome (module doc).

    Attributes
    ----------
    records : tuple of dict
        One record per recording, in study order (see :mod:`actuator_design.work.study.records`), with
        ``cached`` set when it came from the resume cache.
    groups : tuple of GroupResult
        Best first.
    envelope : str
        The envelope the groups were scored against.
    """

    records: tuple
    groups: tuple
    envelope: str = "klute2002"

    @property
    def failed(self) -> tuple:
        """The records of the recordings that failed."""
        return tuple(r for r in self.records if r["status"] != "ok")

    @property
    def ok(self) -> bool:
        """True when no recording and no group failed."""
        return not self.failed and all(g.fit is not None for g in self.groups)

    def __repr__(self) -> str:
        return (f"StudyResult({len(self.records)} recordings, {len(self.failed)} failed, "
                f"{len(self.groups)} groups)")

    def to_frame(self):
        """The tidy table (module doc) as a DataFrame, columns :data:`COLUMNS`."""
        import pandas as pd

        rows = [row for record in self.records for row in _file_rows(record)]
        for rank, group in self._ranked():
            rows.extend(group.part_rows(rank))
        frame = pd.DataFrame(rows, columns=list(COLUMNS))
        frame["cached"] = frame["cached"].astype("boolean")
        for column in ("n", "rank"):
            frame[column] = frame[column].astype("Int64")
        return frame

    def ranking(self):
        """One row per group, best first: rank, actuator, condition, files, verdict, score, error."""
        import pandas as pd

        frame = pd.DataFrame([{"rank": rank, "actuator": g.actuator, "condition": g.condition, "files": g.files,
                               "verdict": g.score.verdict if g.score else None,
                               "score": float(g.score.score) if g.score else None, "error": g.error}
                              for rank, g in self._ranked()])
        if len(frame):
            frame["rank"] = frame["rank"].astype("Int64")
        return frame

    def _ranked(self):
        """``(rank, group)`` best first; a group without a score has no rank (None)."""
        return [(i if g.score is not None else None, g) for i, g in enumerate(self.groups, start=1)]

    def to_dict(self) -> dict:
        """The study as JSON-able data (what ``study --json`` prints, with ``schema_version``)."""
        return {"schema_version": SCHEMA_VERSION, "kind": "study", "envelope": self.envelope,
                "recordings": len(self.records), "failed": [{"file": r["entry"]["file"], "error": r["error"]}
                                                            for r in self.failed],
                "cached": sum(bool(r.get("cached")) for r in self.records),
                "groups": [dict(rank=rank, actuator=g.actuator, condition=g.condition, files=g.files,
                                verdict=g.score.verdict if g.score else None,
                                score=float(g.score.score) if g.score else None, error=g.error,
                                fit=g.fit.to_dict() if g.fit is not None else None)
                           for rank, g in self._ranked()]}

    def presentation(self):
        """The ranking table, the fitted constants of every group and the failures, for the terminal,
        notebooks and the summary reports."""
        rows = tuple((str(rank) if rank else "—", g.actuator, g.condition or "—", str(g.files),
                      g.score.verdict if g.score else NOT_ASSESSED, f"{g.score.score:.1f}" if g.score else "—",
                      g.error or _failed_criteria(g.score)) for rank, g in self._ranked())
        cached = sum(bool(r.get("cached")) for r in self.records)
        scores = [round(float(g.score.score), 1) for g in self.groups if g.score is not None]
        notes = ([f"{cached} recordings reused from the resume cache"] if cached else []) + (
            ["groups of equal score keep their study order; their fitted constants below tell them apart"]
            if len(set(scores)) < len(scores) else [])
        items = [Table(f"Study: {len(self.records)} recordings, {len(self.groups)} groups, envelope {self.envelope}",
                       ("rank", "actuator", "condition", "files", "verdict", "score", "failed criteria or error"),
                       rows, caption="; ".join(notes) or None, status_column=4)]
        fitted = [(rank, g) for rank, g in self._ranked() if g.fit is not None]
        if fitted:
            items.append(Table("Fitted constants (eq 1 and Hill's eq 2, pooled per group)", CONSTANT_COLUMNS,
                               tuple(_constants_row(rank, g) for rank, g in fitted)))
        for record in self.failed:
            items.append(Line(f"failed: {record['error']}", "fail"))
        return tuple(items)

    def plot(self, ax=None):
        """The groups' scores as horizontal bars, best at the top; returns the Axes."""
        from actuator_design.domain.plotting import axes

        ax = axes(ax)
        names = [g.name for g in self.groups][::-1]
        scores = [float(g.score.score) if g.score else 0.0 for g in self.groups][::-1]
        ax.barh(names, scores, color="C0")
        ax.set_xlim(0, 100)
        ax.set_xlabel("score (0-100)")
        ax.set_title(f"Study ranking against {self.envelope}")
        return ax


__all__ = ["COLUMNS", "CONSTANT_COLUMNS", "GroupResult", "SCHEMA_VERSION", "StudyResult"]
