# mechanics benchmarks
