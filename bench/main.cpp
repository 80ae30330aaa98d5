// One benchmark program for all bench/*.cpp files.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
