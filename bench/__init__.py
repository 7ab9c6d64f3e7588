"""Benchmarks of rapidadapt against the alternatives a user would reach for (issue 7).
`python -m bench` (or `bench/run`) runs every bench/bench_*.py and writes bench/results.md."""
