// The main of every benchmark program (mpcde_add_benchmark): it times libm's baseline code, the
// code the pipeline's programs run.
#include "mpcde/cpu_build/baseline_libm.hpp"

#include <benchmark/benchmark.h>

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
