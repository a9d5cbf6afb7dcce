"""Benchmark suite: measures the tool against its alternatives and its limit, in one process.

Run ``python -m benchmarks`` (full, by hand) or ``python -m benchmarks --quick`` (smoke run in CI:
checks that every case works and asserts no times). Results are written as a Markdown table to
``benchmarks/results/``.
"""
