// glibc's libm picks its code by CPU too: exp, log, pow, sin, cos, tan, atan, atan2, asin, acos
// (and others) have builds with fused multiply-adds, taken where the CPU has FMA or FMA4, whose
// results differ in the last bit from those of the baseline build every x86-64 CPU runs (exp: 7
// in 10,000 arguments). A flight is full of such calls, in our code and in Eigen's and the
// standard library's, so every program of the pipeline runs libm's baseline code: glibc takes
// the CPU features that GLIBC_TUNABLES masks as absent, and reads it only at a program's start.
#pragma once

#include <optional>
#include <string>

namespace mpcde::cpu_build {

// The GLIBC_TUNABLES value that also masks FMA and FMA4 (glibc.cpu.hwcaps), given the current
// value (null: unset); nullopt when the current value masks both already.
std::optional<std::string> tunables_for_baseline_libm(const char* current);

// Called first thing by each program's main, before any thread starts: unless GLIBC_TUNABLES
// masks FMA and FMA4 already, restarts the program (the same process, arguments and
// environment; exec of /proc/self/exe) with them masked. Set the variable beforehand to skip
// the restart, as under valgrind (which by default runs a restarted program natively). Where it
// cannot restart (an exec that fails, a set-user-ID program, a program started through the
// dynamic loader by name) the program goes on as it started, the variable as it was, and says
// so on stderr.
void use_baseline_libm(char** argv);

}  // namespace mpcde::cpu_build
