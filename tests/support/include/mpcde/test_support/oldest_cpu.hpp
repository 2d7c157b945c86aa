// The environment that makes a program of the pipeline run as on the oldest x86-64 CPU: every
// optimised build of ours (MPCDE_KERNELS), of OpenCV's dispatch and of glibc's (libm, the string
// functions) turned off, glibc told that the features its dispatch asks for past SSE2 are absent
// (a superset of what every program masks itself, mpcde/cpu_build/baseline_libm.hpp; glibc
// ignores a name it does not know). A shell prefix for a command line.
#pragma once

namespace mpcde::testing {

inline constexpr char kAsOnTheOldestCpu[] =
    "MPCDE_KERNELS=baseline OPENCV_CPU_DISABLE=AVX512F,AVX512-SKX,AVX2,FMA3,AVX,FP16,SSE4.2,SSE4.1 "
    "GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX,-AVX2,-AVX512F,-AVX512VL,-AVX512BW,-AVX512DQ,-AVX512CD,-FMA,-FMA4,"
    "-F16C,-SSSE3,-SSE4_1,-SSE4_2,-POPCNT,-LZCNT,-MOVBE,-BMI1,-BMI2,-ERMS,-FSRM ";

// A program started as a user starts it: the test programs run restarted on libm's baseline code
// (mpcde/cpu_build/baseline_libm.hpp), and their children would inherit that.
inline constexpr char kAsAUserStartsIt[] = "env -u GLIBC_TUNABLES ";

}  // namespace mpcde::testing
