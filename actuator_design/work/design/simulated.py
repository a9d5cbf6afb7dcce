"""A design's bench campaign simulated on the pneumatic rig, and analysed as measured data.

:func:`simulate_bench` runs, on the design's rig (:func:`.rig.design_rig`) with the solve_ivp
simulator (:mod:`actuator_design.work.simulation`), what a bench campaign records
(:class:`BenchPlan`):

- isometric holds at maximal pressure at several lengths (the valve opens, the chamber fills through
  it and the force settles), and, when the bladder carries a passive force, the same holds unpressurized;
- quick releases from Lo against a mass with a constant force (a hanging weight), several loads;
- a valve step at Lo (open, hold, exhaust): the activation dynamics.

:func:`bench_frames` writes the recordings as rig tables (``time [s]``, ``length [m]``,
``force [N]``, ``pressure [kPa]``, ``trigger``, ``trial``), and :func:`analyse_bench` puts them
through the SAME stages as measured recordings: the extraction and fit of
:func:`~actuator_design.work.bench_fit.fit_bench` (isometric plateaus with the passive force
subtracted, release velocities over the constant-force phase, each normalized by FL at its own
length), the candidate of :func:`~actuator_design.work.pipeline.fit_candidate` and the score stage.
The Lo of a McKibben muscle is its rest length (:mod:`.batch`), given to the fit as a measured Lo is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from actuator_design.domain.design import Design
from actuator_design.domain.pneumatic import Load
from actuator_design.errors import ValidationError
from actuator_design.models.valve import AIR_GAS_CONSTANT, REFERENCE_DENSITY, REFERENCE_TEMPERATURE
from actuator_design.work.design.rig import design_rig
from actuator_design.work.options import FitOptions, PipelineOptions
from actuator_design.work.simulation import Supply, rise_fall_times, simulate_isometric, simulate_quick_release, \
    simulate_valve_step


#: Largest number of samples a simulated bench records (about 160 MB of channels): beyond it a design's
#: chamber fills so slowly against its valve that the campaign would last hours.
MAX_SIMULATED_SAMPLES = 4e6
#: What design mode advises for a simulated release that gave no point (the extractor's own advice
#: is for a measured recording: a window or the ``workloop`` command).
RELEASE_ADVICE = ("in a design, a damper ([damper]) or viscous braid friction (friction.viscous_n_s_per_m) "
                  "steadies a muscle that bounces after its release")


@dataclass(frozen=True)
class BenchPlan:
    """What the simulated campaign records.

    The defaults record five holds over 0.8–1.0 L0 and six releases over 0.15–0.9 of the hold force,
    each followed for 40 ms before a stop at 0.93 L0: enough for the extractor's constant-force window
    and short enough for ``design predict`` to stay within its time budget. A campaign's own protocol
    (``tests/test_design_closure.py``) is given field by field.

    Attributes
    ----------
    lengths : tuple of float
        Isometric hold lengths [L/L0].
    load_fractions : tuple of float
        Quick-release loads as fractions of the isometric force held at Lo.
    loads_n : tuple of float or None
        Quick-release loads [N] instead of fractions (a campaign's own loads).
    lever_mass_kg : float
        Moving mass of the force-clamped lever [kg].
    stop : float
        Length of the lever's stop [L/L0].
    sample_rate_hz : float
        Sample rate of every recording [Hz].
    open_s, hold_s : float
        Isometric holds: the valve opens at ``open_s`` and the record ends ``hold_s`` later [s].
    release_s, after_s : float
        Releases: the hold lasts ``release_s`` and the record ``after_s`` after the release [s].
    step_s : float
        Valve step: open at ``step_s / 4``, exhaust at ``step_s``, record ``2 step_s`` [s] (at least 8
        fill time constants, :func:`simulate_bench`).
    """

    lengths: tuple = (0.80, 0.85, 0.90, 0.95, 1.0)
    load_fractions: tuple = (0.15, 0.3, 0.45, 0.6, 0.75, 0.9)
    loads_n: tuple | None = None
    lever_mass_kg: float = 0.1
    stop: float = 0.93
    sample_rate_hz: float = 1000.0
    open_s: float = 0.1
    hold_s: float = 0.5
    release_s: float = 0.08
    after_s: float = 0.04
    step_s: float = 0.4

    def to_dict(self) -> dict:
        """JSON-ready dict of the plan."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class SimulatedBench:
    """The recordings of one simulated campaign (:class:`~actuator_design.work.simulation.SimulatedRecording`).

    Attributes
    ----------
    isometric, passive, releases : tuple
        Pressurized holds, unpressurized holds (empty without a bladder stiffness), quick releases.
    step : SimulatedRecording
        The valve step at Lo.
    loads_n : tuple of float
        The release loads [N].
    supply_pa : float
        Gauge supply pressure [Pa].
    """

    isometric: tuple
    passive: tuple
    releases: tuple
    step: object
    loads_n: tuple
    supply_pa: float


def fill_time_constant(rig, length_m: float) -> float:
    """``tau = V / (C p0)`` [s]: the chamber volume over the valve's choked volume flow per pascal of
    supply at the reference density (ISO 6358: ``q_m* = C rho0 p_s``, so ``tau = V p_s rho_s /
    q_m* = V / (C p0)`` for the air at the supply's state); the fill's time scale."""
    return float(rig.muscle.volume(length_m)) / (rig.valve.conductance_m3_s_pa * REFERENCE_DENSITY
                                                 * AIR_GAS_CONSTANT * REFERENCE_TEMPERATURE)


def _refuse_too_long(design: Design, rig, plan: BenchPlan, tau: float, duration: float, step_s: float) -> None:
    """Refuse a campaign that would record more than :data:`MAX_SIMULATED_SAMPLES` samples: holds of
    ``duration`` [s], the releases, and the valve step (``2 step_s`` at four times the sample rate)."""
    holds = len(plan.lengths) * (2 if design.muscle.bladder_stiffness_n_per_m > 0 else 1)
    n_releases = len(plan.loads_n or plan.load_fractions)
    fs = plan.sample_rate_hz
    samples = fs * (holds * duration + n_releases * (plan.release_s + plan.after_s) + 2 * step_s * 4)
    if not samples <= MAX_SIMULATED_SAMPLES:
        raise ValidationError(
            f"a simulated bench of {design.name!r} would record {samples:.3g} samples: the chamber's fill time "
            f"constant is {tau:.3g} s (chamber {float(rig.muscle.volume(design.rest_length_m)) * 1e6:.3g} ml on a "
            f"valve of {rig.valve.conductance_m3_s_pa * 1e8:.3g} dm3/(s bar)), beyond the "
            f"{MAX_SIMULATED_SAMPLES:.0e} samples the simulator records; check muscle.rest_length_mm, "
            "muscle.diameter_mm and drive.sonic_conductance_dm3_s_bar, or predict without the simulated bench "
            "(--no-simulation)")


def simulate_bench(design: Design, plan: BenchPlan = BenchPlan()) -> SimulatedBench:
    """Simulate the campaign of ``plan`` on the design's rig (module docstring). Holds and the valve step
    last at least 6 and 8 fill time constants (:func:`fill_time_constant`), so a large muscle on a
    small valve settles."""
    rig = design_rig(design)
    L0, fs = design.rest_length_m, plan.sample_rate_hz
    tau = fill_time_constant(rig, L0)
    duration = plan.open_s + max(plan.hold_s, 0.25 + 6.0 * tau)
    step_s = max(plan.step_s, 8.0 * tau)
    _refuse_too_long(design, rig, plan, tau, duration, step_s)
    iso = tuple(simulate_isometric(rig, l * L0, duration, fs, Supply(open_s=plan.open_s)) for l in plan.lengths)
    passive = ()
    if design.muscle.bladder_stiffness_n_per_m > 0:
        passive = tuple(simulate_isometric(rig, l * L0, duration, fs, Supply(open_s=math.inf)) for l in plan.lengths)
    hold = float(rig.tension(L0, 0.0, rig.valve.supply_pressure_pa))
    loads = tuple(float(w) for w in plan.loads_n or [f * hold for f in plan.load_fractions])
    releases = tuple(simulate_quick_release(rig, Load(plan.lever_mass_kg, w), L0, plan.release_s,
                                            plan.release_s + plan.after_s, fs, plan.stop * L0) for w in loads)
    step = simulate_valve_step(rig, L0, step_s / 4, step_s, 2 * step_s, 4 * fs)
    return SimulatedBench(iso, passive, releases, step, loads, rig.valve.supply_pressure_pa)


@dataclass(frozen=True)
class SensorNoise:
    """Gaussian sensor noise and constant sensor offsets a rig adds to what it records (SI).

    Attributes
    ----------
    force_n, length_m, pressure_pa : float
        Noise standard deviations of the load cell [N], length transducer [m], pressure transducer [Pa].
    force_offset_n, length_offset_m, pressure_offset_pa : float
        Their constant offsets.
    seed : int
        Seed of the generator (:func:`numpy.random.default_rng`).
    """

    force_n: float = 0.0
    length_m: float = 0.0
    pressure_pa: float = 0.0
    force_offset_n: float = 0.0
    length_offset_m: float = 0.0
    pressure_offset_pa: float = 0.0
    seed: int = 0

    @classmethod
    def from_recording(cls, recording: dict, seed: int = 0) -> "SensorNoise":
        """From a generator's ``recording`` table (keys ``force_noise_n``, ``force_offset_n``, ...)."""
        return cls(recording["force_noise_n"], recording["length_noise_m"], recording["pressure_noise_pa"],
                   recording["force_offset_n"], recording["length_offset_m"], recording["pressure_offset_pa"], seed)


def _frame(recordings, supply_pa: float, first_trial: int = 1, noise: SensorNoise | None = None, rng=None):
    """Recordings one after another as a rig table with units in the labels and a trial column.

    The ``pressure`` column is the activation the rig applies, the supply pressure while the valve is
    open (a regulator's reading), not the chamber's pressure, which falls while a release shortens the
    muscle: every trial of the campaign is then at the one maximal activation level. With ``noise``,
    the sensors' Gaussian noise is added (drawn from ``rng``).
    """
    import pandas as pd

    parts, t0 = [], 0.0
    for number, rec in enumerate(recordings, start=first_trial):
        dt = rec.duration_s / rec.time_s.size
        is_open = rec.trigger if rec.protocol != "quick release" else np.ones_like(rec.trigger)
        channels = {"length [m]": rec.length_m, "force [N]": rec.force_n, "pressure [kPa]": supply_pa * is_open / 1e3}
        if noise is not None:
            for key, sd, offset in (("length [m]", noise.length_m, noise.length_offset_m),
                                    ("force [N]", noise.force_n, noise.force_offset_n),
                                    ("pressure [kPa]", noise.pressure_pa / 1e3, noise.pressure_offset_pa / 1e3)):
                channels[key] = channels[key] + offset + rng.normal(0.0, sd, rec.time_s.size)
        parts.append(pd.DataFrame({"time [s]": rec.time_s + t0, **channels, "trigger": rec.trigger,
                                   "trial": float(number)}))
        t0 += rec.duration_s + dt
    return pd.concat(parts, ignore_index=True)


def bench_frames(bench: SimulatedBench, noise: SensorNoise | None = None) -> tuple:
    """``(isometric, releases)`` rig tables of a simulated campaign (passive holds after the pressurized),
    with the sensors' ``noise`` added when given."""
    rng = np.random.default_rng(noise.seed) if noise is not None else None
    holds = bench.isometric + bench.passive
    return (_frame(holds, bench.supply_pa, noise=noise, rng=rng),
            _frame(bench.releases, bench.supply_pa, noise=noise, rng=rng))


@dataclass(frozen=True)
class BenchAnalysis:
    """A simulated campaign analysed like measured data.

    Attributes
    ----------
    bench : SimulatedBench
    fit : FitReport
        Extraction and fit of the isometric holds and of every release that gave a point
        (:func:`~actuator_design.work.bench_fit.fit_point_sets`).
    points : tuple of BenchPoint
        The extracted points.
    refused : tuple of (float, str)
        Releases that gave no point: load [N] and the extractor's reason (e.g. no constant-force phase:
        the muscle reaches the length where it carries the load within milliseconds and bounces).
    candidate : Candidate
        The fit's candidate, scored on its measured samples.
    score : Score
    rise_s, fall_s : float
        10-90 % force rise after the valve opens and 90-10 % fall after it exhausts [s].
    """

    bench: SimulatedBench
    fit: object
    points: tuple
    refused: tuple
    candidate: object
    score: object
    rise_s: float
    fall_s: float

    def to_dict(self) -> dict:
        """JSON-ready summary: plan loads, points, refused releases, Hill fit, score, step times."""
        fv = self.fit.force_velocity
        return {"loads_n": list(self.bench.loads_n),
                "points": [{"protocol": p.protocol, "trial": p.trial, "length_mm": p.length_m * 1e3,
                            "force_n": p.force_n, "velocity_mm_s": (p.velocity_m_s or 0.0) * 1e3}
                           for p in self.points],
                "refused_releases": [{"load_n": w, "reason": why} for w, why in self.refused],
                "hill": None if fv is None else {"a_rel": fv.a_rel, "b_rel": fv.b_rel},
                "score": self.score.to_dict(), "rise_s": self.rise_s, "fall_s": self.fall_s}


def _extracted(frame, options, name: str):
    """The points of one simulated rig table named ``name`` (the extraction of measured recordings)."""
    from actuator_design.work.bench_fit import extract_points
    from actuator_design.work.rigs.frames import tidy_frame

    return list(extract_points([tidy_frame(frame, source=name)], options).points)


def design_reason(message: str) -> str:
    """The extractor's reason for a simulated release, its advice for measured data (``--window``, the
    ``workloop`` command) replaced by :data:`RELEASE_ADVICE`."""
    clauses = [c for c in message.split("; ") if "--window" not in c and "`actuator-design" not in c]
    return "; ".join(clauses + [RELEASE_ADVICE])


def analyse_bench(design: Design, bench: SimulatedBench, envelope, settings, v_lo_m_s: float | None = None,
                  name: str | None = None, noise: SensorNoise | None = None) -> BenchAnalysis:
    """Extract, fit and score a simulated campaign with the stages measured recordings go through.

    Each release is extracted on its own, so one without a constant-force phase is reported in
    :attr:`BenchAnalysis.refused` instead of ending the analysis.

    Parameters
    ----------
    design : Design
    bench : SimulatedBench
    envelope : Envelope
    settings : CompareSettings
    v_lo_m_s : float, optional
        VLo [m/s] the release velocities are divided by; default the fitted Hill V0 (as for measured data).
    name : str, optional
        Candidate name (default ``"<design> (simulated)"``).
    noise : SensorNoise, optional
        Sensor noise added to the recordings before they are extracted (default none).
    """
    from actuator_design.work.bench_fit import fit_point_sets
    from actuator_design.work.pipeline import fit_candidate, score

    label = name or f"{design.name} (simulated)"
    options = PipelineOptions(fit=FitOptions(lo_m=design.rest_length_m, v_lo_m_s=v_lo_m_s), compare=settings)
    holds, _ = bench_frames(bench, noise)
    rng = np.random.default_rng(noise.seed + 1) if noise is not None else None
    released, refused = [], []
    for number, (load, rec) in enumerate(zip(bench.loads_n, bench.releases), start=1):
        try:
            released += _extracted(_frame([rec], bench.supply_pa, number, noise, rng), options,
                                   f"simulated releases, {load:.4g} N")
        except ValidationError as exc:
            refused.append((load, design_reason(exc.message)))
    fit = fit_point_sets([_extracted(holds, options, "simulated isometric holds"), released], options, label)
    candidate = fit_candidate(fit, [label], name=label)
    times = rise_fall_times(bench.step)
    return BenchAnalysis(bench, fit, tuple(fit.points or ()), tuple(refused), candidate,
                         score(candidate, options, envelope), float(times["rise_s"]), float(times["fall_s"]))


__all__ = ["RELEASE_ADVICE", "design_reason", "BenchPlan", "SensorNoise", "SimulatedBench", "BenchAnalysis", "simulate_bench", "bench_frames",
           "analyse_bench", "fill_time_constant"]
