// libFuzzer harness of the detector's portable engine: the input's first byte picks the input
// size (8 to 22 pixels), the rest is an ONNX model's bytes. A model that loads is run once on
// each kernel build the CPU has. Besides the sanitizers' findings it aborts when a loaded model's
// output does not fill its shape, or when the builds' outputs differ in any bit but a NaN's
// payload (the engine's promise: the same boxes on every CPU). `fuzz_onnx_model --write-seeds
// DIR` writes its starting corpus: the small models of the engine's tests.
#include "mpcde/detector/portable_net.hpp"
#include "seed_corpus.hpp"
#include "mpcde/detector/testing/onnx_models.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace mpcde::detector;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz onnx_model: %s\n", what.c_str());
  std::abort();
}

// The builds' promise is every number to the bit. A NaN's bits are not one of them: where two
// NaNs meet, IEEE 754 lets the result carry either's payload, so the order of the operands the
// compiler picks decides it, and no decision downstream reads a payload.
bool same_bits_or_both_nan(float a, float b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void write_seeds(const std::string& dir) {
  std::vector<mpcde::onnx::ModelProto> models = {test_models::every_operator()};
  const std::vector<test_models::Conv> convs = {{3, 4, 3, 1, 1}, {3, 17, 3, 2, 1}, {3, 2, 1, 1, 0}, {3, 5, 5, 3, 2}};
  for (const auto& c : convs) {
    std::vector<float> w(std::size_t(c.out_channels) * c.in_channels * c.kernel * c.kernel), b(c.out_channels);
    for (std::size_t k = 0; k < w.size(); ++k) w[k] = float(int(k % 5) - 2) / 4;
    models.push_back(test_models::one_conv(c, w, b));
  }
  for (std::size_t k = 0; k < models.size(); ++k) {
    mpcde::fuzz::write_file(dir + "/seed" + std::to_string(k), std::string(1, char(2 * k)) + models[k].SerializeAsString());
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  return mpcde::fuzz::write_seeds_if_asked(argc, argv, [](const mpcde::fuzz::SeedRequest& request) { write_seeds(request.dir); });
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int input_size = 8 + 2 * (data[0] % 8);
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::vector<mpcde::cpu_build::Build> builds = mpcde::cpu_build::builds_here();
  std::vector<float> image(3 * input_size * input_size);
  for (std::size_t k = 0; k < image.size(); ++k) image[k] = float(k % 17) / 16;
  std::vector<std::vector<float>> outputs;
  for (mpcde::cpu_build::Build build : builds) {
    try {
      PortableNet net(PortableNet::FromBytes{}, bytes, input_size, build);
      long expected = 1;
      for (int d : net.output_shape()) expected *= d;
      outputs.push_back(net.forward(image));
      if (long(outputs.back().size()) != expected) fail("an output that does not fill its shape");
    } catch (const std::runtime_error&) {
      if (!outputs.empty()) fail("a model one build runs and another refuses");
      return 0;  // refused, with a message: what a bad model must get
    }
  }
  for (const auto& out : outputs) {
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (!same_bits_or_both_nan(out[k], outputs[0][k])) fail("kernel builds whose outputs differ");
    }
  }
  return 0;
}
