"""A notebook session with actuator_design, as a script: DataFrames in, fit, check, plot, report.

Run it from the repository (or anywhere the package is installed)::

    python examples/notebook_session.py [OUTPUT_DIR]

It reads the bundled McKibben campaign (``data/bench/``) into DataFrames with ``read_rig``, fits the
force-length and force-velocity laws of Klute et al. (2002), checks them against the published
envelope, plots the fits over the literature band and writes the design report (HTML and PDF) into
OUTPUT_DIR (default ``reports/``). Every step is the one the CLI runs (``actuator-design report``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no screen needed; in Jupyter, leave the default backend

import matplotlib.pyplot as plt  # noqa: E402

import actuator_design as ad  # noqa: E402
from actuator_design.resources import data_file  # noqa: E402


def main(output: Path) -> None:
    bench = data_file("bench")
    holds = ad.read_rig(bench / "mckibben_bare_isometric.csv")      # tidy, SI, provenance in attrs
    releases = ad.read_rig(bench / "mckibben_bare_quick_release.tdms")
    print(holds.attrs["actuator_design"]["reader"], len(holds), "rows;",
          releases.attrs["actuator_design"]["reader"], len(releases), "rows")

    extraction = ad.extract([holds, releases])                       # the steady-state points
    print(extraction)
    print(extraction.to_frame()[["protocol", "length_m", "force_n", "velocity_m_s"]].head())

    fit = ad.fit([holds, releases], lo=0.300)                        # Lo = 300 mm, the rest length
    print(fit)
    print(fit.report())

    score = ad.check(fit)                                            # the published eq (3) envelope
    print(score)
    print(score.to_frame()[["name", "status", "margin"]].to_string(index=False))

    figure, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    fit.plot(left, part="force_length")
    fit.plot(right, part="force_velocity")
    output.mkdir(parents=True, exist_ok=True)
    figure.savefig(output / "notebook_fits.png", dpi=100)

    assessment = ad.assess([holds, releases], lo=0.300, name="McKibben muscle, bare")
    written = ad.write_report(assessment, output / "notebook_session", force=True)
    print(assessment.verdict, assessment.score.score, [str(p) for p in written])


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("reports"))
