"""The DMC protocol timeline: waits before steps, sine waves and ramps that take time, trains that repeat
until switched off; header fields that name a protocol."""

from __future__ import annotations

import pytest

from actuator_design.work.extract.protocol import metadata_protocol, protocol_events


def _step(wait, action, values=(), port="Stimulator"):
    return {"wait_s": wait, "action": action, "port": port, "parameter_values": list(values)}


def test_workloop_timeline_matches_its_recorded_length_and_stim_channel():
    """workloop.ddf: train .012,300,0.2,4,28; wait 0.01 s, sine 28 Hz x 6; train off; wait 0.1 s, stop.
    Its Stim channel shows 6 trains of 4 pulses from 0.0121 s every 1/28 s; the record lasts 0.3243 s."""
    events = protocol_events([_step(0, "Stimulus-Train", (0.012, 300, 0.2, 4, 28)),
                              _step(0.01, "Sine Wave", (28, 3.15, 6), "Length Out"),
                              _step(0, "Stimulus-Train", (0, 0, 0, 0, 0)), _step(0.1, "Stop")])
    sine = next(e for e in events if e.kind == "sine wave")
    train = next(e for e in events if e.kind == "train")
    assert sine.start_s == pytest.approx(0.01) and sine.end_s == pytest.approx(0.01 + 6 / 28)
    assert len(train.pulses_s) == 6
    assert [a for a, _ in train.pulses_s] == pytest.approx([0.012 + k / 28 for k in range(6)])
    assert train.pulses_s[0][1] - train.pulses_s[0][0] == pytest.approx(3 / 300 + 0.2e-3)   # 4 pulses, not 4 s
    assert train.labels["pulses"] == 4


def test_ramp_takes_time_and_stimuli_do_not():
    events = protocol_events([_step(0.1, "Stimulus-Tetanus", (0.05, 100, 0.5, 0.3)),
                              _step(0.2, "Ramp", (-1.0, 0.15), "Length Out"),
                              _step(0.05, "Stimulus-Twitch", (0.01, 0.2)), _step(0.3, "Stop")])
    by_kind = {e.kind: e for e in events}
    assert by_kind["tetanus"].start_s == pytest.approx(0.15) and by_kind["tetanus"].end_s == pytest.approx(0.45)
    assert by_kind["length ramp"].start_s == pytest.approx(0.3) and by_kind["length ramp"].end_s == pytest.approx(0.45)
    assert by_kind["twitch"].start_s == pytest.approx(0.3 + 0.15 + 0.05 + 0.01)


@pytest.mark.parametrize("header, expected", [
    ({"quick_release.protocol": "quick release, isotonic"}, "isotonic"),
    ({"Test type": "Isometric holds"}, "isometric"),
    ({"file.experiment": "work loop at 10 Hz"}, "work loop"),
    ({"Specimen": "PAM-300x10"}, None),
])
def test_header_fields_that_name_a_protocol(header, expected):
    found = metadata_protocol(header)
    assert (found[0] if found else None) == expected
    if found:
        assert found[1].startswith("file metadata: ")
