# Google Benchmark programs (speed is measured here, not in tests)
