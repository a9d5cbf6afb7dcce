"""``python -m benchmarks [--quick] [--only CASE] [-o FILE]``."""

from benchmarks.run import main

raise SystemExit(main())
