"""Reading bench data from real test rigs into one tidy, validated table in SI units.

Formats (detected from the content, overridable): Aurora Scientific DMC ``.ddf``, generic CSV, Instron
Bluehill-style CSV, Excel ``.xlsx``, NI TDMS and parquet (see the README's "Rig files" section). Channels are mapped to the
tidy columns by ``--map`` items, a TOML rig profile, or defaults (:mod:`.mapping`); units are converted
with pint (:mod:`actuator_design.units`); the table and its metadata are described in :mod:`.tidy`.

Public API::

    from actuator_design.work.rigs import read_bench, iter_bench_chunks, iter_bench_arrays, inspect_rig, save_bench
"""

from actuator_design.work.rigs.bench import inspect_rig, iter_bench_arrays, iter_bench_chunks, read_bench, save_bench
from actuator_design.work.rigs.stream import BenchStream, open_bench
from actuator_design.work.rigs.mapping import RigProfile, load_profile, profile_to_toml
from actuator_design.work.rigs.tidy import ATTRS_KEY, COLUMNS

__all__ = ["read_bench", "open_bench", "BenchStream", "iter_bench_chunks", "iter_bench_arrays", "inspect_rig", "save_bench", "RigProfile", "load_profile",
           "profile_to_toml", "ATTRS_KEY", "COLUMNS"]
