// The instruction-set builds of the code that is compiled once per x86-64 level (the detector's
// convolution, the distance transforms): every build of such code computes bit-identical
// results, so which one runs changes only the speed, never a flight.
#pragma once

#include <string>
#include <vector>

namespace mpcde::cpu_build {

enum class Build { kBaseline, kAvx2, kAvx512 };

// The builds this CPU runs, slowest (baseline: SSE2, every x86-64) first.
std::vector<Build> builds_here();
bool runs_here(Build build);
// baseline, avx2, avx512.
std::string build_name(Build build);
// The fastest build here, unless the environment's MPCDE_KERNELS names another (for the test
// that a flight does not depend on the build); std::runtime_error, naming the builds this CPU
// runs, if it names none of them.
Build chosen_build();

}  // namespace mpcde::cpu_build
