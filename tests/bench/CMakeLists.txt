# Benchmarks, run on demand (not part of ctest).
