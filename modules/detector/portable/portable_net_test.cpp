// The portable engine against independent references: a direct sum in double for the
// convolution, OpenCV's DNN for the committed model; and its two kernel builds against each other.
#include "mpcde/detector/portable_net.hpp"

#include "portable/onnx_subset.pb.h"

#include <gtest/gtest.h>
#include <opencv2/dnn.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace mpcde::detector {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("mpcde_portable_" + name + ".onnx")).string();
}

onnx::TensorProto tensor(const std::string& name, const std::vector<int>& shape, const std::vector<float>& values) {
  onnx::TensorProto t;
  t.set_name(name);
  t.set_data_type(1);
  for (int d : shape) t.add_dims(d);
  t.set_raw_data(std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float)));
  return t;
}

void add_ints(onnx::NodeProto& node, const std::string& name, const std::vector<int>& values) {
  auto* a = node.add_attribute();
  a->set_name(name);
  for (int v : values) a->add_ints(v);
}

struct ConvCase {
  int in_channels, out_channels, size, kernel, stride, pad;
};

// One Conv from input "x" to output "y" with weights w and bias b.
std::string write_conv_model(const ConvCase& c, const std::vector<float>& w, const std::vector<float>& b,
                             const std::string& op = "Conv") {
  onnx::ModelProto model;
  auto* graph = model.mutable_graph();
  graph->add_input()->set_name("x");
  graph->add_output()->set_name("y");
  *graph->add_initializer() = tensor("w", {c.out_channels, c.in_channels, c.kernel, c.kernel}, w);
  *graph->add_initializer() = tensor("b", {c.out_channels}, b);
  auto* node = graph->add_node();
  node->set_op_type(op);
  node->set_name("conv");
  node->add_input("x");
  node->add_input("w");
  node->add_input("b");
  node->add_output("y");
  add_ints(*node, "kernel_shape", {c.kernel, c.kernel});
  add_ints(*node, "strides", {c.stride, c.stride});
  add_ints(*node, "pads", {c.pad, c.pad, c.pad, c.pad});
  const std::string path = temp_path(op + std::to_string(c.in_channels) + "_" + std::to_string(c.out_channels));
  std::ofstream out(path, std::ios::binary);
  model.SerializeToOstream(&out);
  return path;
}

std::vector<float> random_values(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// The engine's input is [1, 3, S, S]; the convolution cases take three input channels.
TEST(PortableNet, ConvolutionIsTheDirectSumInDouble) {
  const std::vector<ConvCase> cases = {{3, 16, 11, 3, 2, 1}, {3, 5, 9, 1, 1, 0}, {3, 37, 13, 3, 1, 1},
                                       {3, 20, 10, 5, 3, 2}, {3, 1, 7, 7, 1, 0}};
  for (const ConvCase& c : cases) {
    const auto w = random_values(std::size_t(c.out_channels) * c.in_channels * c.kernel * c.kernel, 1);
    const auto b = random_values(c.out_channels, 2);
    const auto x = random_values(std::size_t(c.in_channels) * c.size * c.size, 3);
    for (KernelBuild build : {KernelBuild::kBaseline, KernelBuild::kAvx2}) {
      if (build == KernelBuild::kAvx2 && !__builtin_cpu_supports("avx2")) continue;
      PortableNet net(write_conv_model(c, w, b), c.size, build);
      const int out = (c.size + 2 * c.pad - c.kernel) / c.stride + 1;
      ASSERT_EQ(net.output_shape(), (std::vector<int>{1, c.out_channels, out, out}));
      const std::vector<float>& y = net.forward(x);
      double worst = 0;
      for (int m = 0; m < c.out_channels; ++m) {
        for (int oy = 0; oy < out; ++oy) {
          for (int ox = 0; ox < out; ++ox) {
            double sum = b[m];
            for (int ch = 0; ch < c.in_channels; ++ch) {
              for (int ky = 0; ky < c.kernel; ++ky) {
                for (int kx = 0; kx < c.kernel; ++kx) {
                  const int iy = oy * c.stride + ky - c.pad, ix = ox * c.stride + kx - c.pad;
                  if (iy < 0 || ix < 0 || iy >= c.size || ix >= c.size) continue;
                  sum += double(w[((m * c.in_channels + ch) * c.kernel + ky) * c.kernel + kx]) *
                         x[(ch * c.size + iy) * c.size + ix];
                }
              }
            }
            worst = std::max(worst, std::abs(sum - y[(m * out + oy) * out + ox]));
          }
        }
      }
      EXPECT_LT(worst, 1e-5) << c.out_channels << " channels, kernel " << c.kernel << ", stride " << c.stride;
    }
  }
}

std::vector<float> test_image(int size) {
  std::vector<float> image(3 * std::size_t(size) * size);
  for (std::size_t k = 0; k < image.size(); ++k) image[k] = float((k * 2654435761u) % 256) / 255.f;
  return image;
}

TEST(PortableNet, ItsKernelBuildsGiveBitIdenticalOutputs) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  PortableNet baseline(MPCDE_DETECTOR_MODEL, 320, KernelBuild::kBaseline);
  PortableNet avx2(MPCDE_DETECTOR_MODEL, 320, KernelBuild::kAvx2);
  const auto image = test_image(320);
  const std::vector<float>& a = baseline.forward(image);
  const std::vector<float>& b = avx2.forward(image);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

TEST(PortableNet, TheCommittedModelGivesOpenCvsOutputs) {
  PortableNet net(MPCDE_DETECTOR_MODEL, 320);
  cv::dnn::Net reference = cv::dnn::readNetFromONNX(MPCDE_DETECTOR_MODEL);
  const auto image = test_image(320);
  reference.setInput(cv::Mat(std::vector<int>{1, 3, 320, 320}, CV_32F, const_cast<float*>(image.data())));
  const cv::Mat expected = reference.forward();
  const std::vector<float>& got = net.forward(image);
  ASSERT_EQ(net.output_shape(), (std::vector<int>{1, 5, 2100}));
  ASSERT_EQ(expected.total(), got.size());
  const float* e = expected.ptr<float>();
  double worst_box = 0, worst_score = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    double& worst = k < 4 * 2100 ? worst_box : worst_score;  // rows: x, y, w, h (pixels), score
    worst = std::max(worst, double(std::abs(e[k] - got[k])));
  }
  EXPECT_LT(worst_box, 1e-3) << "pixels";
  EXPECT_LT(worst_score, 1e-5);
}

std::string load_error(const std::string& path) {
  try {
    PortableNet net(path, 320);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PortableNet, RefusesWhatItDoesNotRunSayingWhat) {
  const ConvCase c{3, 4, 8, 3, 1, 1};
  const auto w = random_values(4 * 3 * 9, 1), b = random_values(4, 2);
  EXPECT_NE(load_error(write_conv_model(c, w, b, "MaxPool")).find("operator MaxPool (node 'conv') is not one"),
            std::string::npos);

  // The committed model cut short: protobuf finds it truncated.
  std::ifstream in(MPCDE_DETECTOR_MODEL, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = temp_path("truncated");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_EQ(load_error(cut), "not a readable ONNX model");

  // Weights whose input channels do not match the image's three.
  const ConvCase wrong{5, 4, 8, 3, 1, 1};
  const std::string path = write_conv_model(wrong, random_values(4 * 5 * 9, 1), b);
  EXPECT_NE(load_error(path).find("do not fit input [1, 3, 320, 320]"), std::string::npos) << load_error(path);

  // The committed model at another input size: its decoding constants no longer fit.
  try {
    PortableNet net(MPCDE_DETECTOR_MODEL, 416);
    ADD_FAILURE() << "planned at 416";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("are neither equal"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mpcde::detector
