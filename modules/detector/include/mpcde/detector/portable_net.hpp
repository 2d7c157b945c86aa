// A small ONNX engine of our own for the detector's network, so that a seed flies the same on
// every x86-64 CPU: it has no run-time dispatch whose arithmetic depends on the instruction set.
// Its kernels come in a baseline (SSE2), an AVX2 and an AVX-512 build with bit-identical results
// (mpcde/cpu_build); the widest the CPU has runs. It runs the operators of plain conv nets (see operators()) and
// refuses any other model clearly; BoxDetectorConfig::engine = "opencv" runs those.
#pragma once

#include "mpcde/cpu_build/cpu_build.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mpcde::detector {

class PortableNet {
 public:
  // Reads the ONNX model and plans it for one [1, 3, input_size, input_size] input. Throws
  // std::runtime_error saying what is wrong: an unreadable file, an operator or attribute outside
  // the engine's set, shapes that do not fit the input.
  PortableNet(const std::string& path, int input_size, cpu_build::Build build = cpu_build::chosen_build());
  // The same from the model's bytes in memory.
  struct FromBytes {};
  PortableNet(FromBytes, const std::string& bytes, int input_size, cpu_build::Build build = cpu_build::chosen_build());
  ~PortableNet();
  PortableNet(PortableNet&&) noexcept;
  PortableNet& operator=(PortableNet&&) noexcept;

  // Nets of the same model, input size and build share their plan (the weights) and, on each
  // thread, one frame: the memory a run writes, the input among it. So a net's input and output
  // are those of its thread's frame: write the input and run on one thread, and read the output
  // before another net of the same model runs there.

  // Runs the network on an NCHW input of 3 * input_size^2 floats. The output (row-major, in
  // output_shape()) stays valid until the next run of this model on this thread.
  const std::vector<float>& forward(const std::vector<float>& input);
  // The same on an input written in place: row Y of channel C is input_size floats at
  // input_row(C, Y), kept until written again (by any net of the model on the thread).
  float* input_row(int channel, int y);
  const std::vector<float>& forward();
  // A number kept with the input rows, -1 at first and after forward(input): a caller that
  // writes only part of the input notes there what the rest holds (and one that writes rows
  // otherwise sets it back to -1).
  int64_t& input_tag();
  const std::vector<int>& output_shape() const;

  // The ONNX operators the engine runs.
  static std::vector<std::string> operators();

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace mpcde::detector
