# growth benchmarks
