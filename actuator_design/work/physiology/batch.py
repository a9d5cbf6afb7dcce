"""Many work-loop trials of one preparation: a summary table and workloopR's linear drift correction.

:func:`summarize_work_loops` is workloopR's ``summarize_wl_trials``: one row per trial with the mean work
and mean net power of its analysed cycles. :func:`time_correct` is workloopR's ``time_correct``: assuming
the first and last trials were run with the same stimulation, the change between them is taken as a linear
decline of the preparation in time and removed from every trial,
``X_corrected = X − (X_last − X_first) / (t_last − t_first) · (t − t_first)``.
"""

from __future__ import annotations

import os

from actuator_design.errors import ValidationError


def summarize_work_loops(result, times_s=None):
    """One row per trial: protocol facts, workloopR phase, mean work [J] and mean net power [W].

    Parameters
    ----------
    result : WorkLoopResult
        Work loops of the trials, in run order.
    times_s : sequence of float, optional
        When each trial was run [s], any origin; default: the files' modification times (``mtime``,
        as workloopR uses), None for tables.
    """
    import pandas as pd

    rows = []
    for k, t in enumerate(result.trials):
        when = times_s[k] if times_s is not None else (os.stat(t.source).st_mtime if os.path.isfile(t.source)
                                                      else None)
        rows.append({"source": t.source, "trial": t.to_dict()["trial"], "cycle_frequency_hz": t.cycle_frequency_hz,
                     "amplitude_m": t.protocol.get("amplitude_m"), "phase_percent": t.phase_percent,
                     "stimulus_pulses": t.protocol.get("stimulus_pulses"),
                     "stimulus_frequency_hz": t.protocol.get("stimulus_frequency_hz"),
                     "mean_work_j": t.mean_work_j, "mean_power_w": t.mean_power_w, "time_s": when})
    return pd.DataFrame(rows)


def time_correct(summary):
    """Add ``time_corrected_work_j`` and ``time_corrected_power_w`` (workloopR's ``time_correct``).

    Parameters
    ----------
    summary : pandas.DataFrame
        Rows in run order with ``mean_work_j``, ``mean_power_w`` and ``time_s`` [s].

    Raises
    ------
    ValidationError
        Fewer than two trials, a missing time, or first and last trials at the same time.
    """
    if len(summary) < 2 or summary["time_s"].isna().any():
        raise ValidationError("a time correction needs at least two trials, each with its run time (times_s)")
    time = summary["time_s"].astype(float)
    span = time.iloc[-1] - time.iloc[0]
    if span == 0:
        raise ValidationError("the first and last trials have the same run time; give distinct times (times_s)")
    out = summary.copy()
    for column, target in (("mean_work_j", "time_corrected_work_j"), ("mean_power_w", "time_corrected_power_w")):
        values = summary[column].astype(float)
        out[target] = values - (values.iloc[-1] - values.iloc[0]) / span * (time - time.iloc[0])
    return out
