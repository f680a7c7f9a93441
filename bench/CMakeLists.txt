# Benchmarks (bench/README.md).
