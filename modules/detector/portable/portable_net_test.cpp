// The portable engine against independent references: direct sums in double for its operators,
// in float in the kernel's stated order for its bits, OpenCV's DNN for the committed model; and its
// kernel builds against each other.
#include "mpcde/detector/portable_net.hpp"

#include "mpcde/detector/testing/onnx_models.hpp"

#include <gtest/gtest.h>
#include <opencv2/dnn.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

namespace mpcde::detector {
namespace {

using test_models::Conv;

std::string bytes_of(const onnx::ModelProto& model) { return model.SerializeAsString(); }

std::vector<float> random_values(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// The convolution as its definition reads, summed in SUM: [out_channels][out][out]. In float it
// is the arithmetic conv_kernel.hpp states: the bias, then every product (those of the zero
// padding too) added one at a time in the order input channel, kernel row, kernel column; then
// ONNX's Relu if asked.
template <class Sum>
std::vector<Sum> conv_sums(const Conv& c, int size, const std::vector<float>& w, const std::vector<float>& b,
                           const std::vector<float>& x, bool relu = false) {
  const int out = (size + 2 * c.pad - c.kernel) / c.stride + 1;
  std::vector<Sum> y(std::size_t(c.out_channels) * out * out);
  for (int m = 0; m < c.out_channels; ++m) {
    for (int oy = 0; oy < out; ++oy) {
      for (int ox = 0; ox < out; ++ox) {
        Sum sum = b[m];
        for (int ch = 0; ch < c.in_channels; ++ch) {
          for (int ky = 0; ky < c.kernel; ++ky) {
            for (int kx = 0; kx < c.kernel; ++kx) {
              const int iy = oy * c.stride + ky - c.pad, ix = ox * c.stride + kx - c.pad;
              const bool inside = iy >= 0 && ix >= 0 && iy < size && ix < size;
              sum += Sum(w[((m * c.in_channels + ch) * c.kernel + ky) * c.kernel + kx]) *
                     Sum(inside ? x[(ch * size + iy) * size + ix] : 0.f);
            }
          }
        }
        y[(m * out + oy) * out + ox] = relu && !(sum > 0) ? Sum(0) : sum;
      }
    }
  }
  return y;
}

// A strided convolution, its Relu and a second convolution, on an input whose top and bottom
// rows repeat as a letterbox's grey bands do (the engine copies the outputs of repeated input
// rows rather than computing them): every output equals the float sums to the bit, in every build.
// The second one's output is 13 wide, odd, so that it too is summed directly (not by Winograd's
// transform).
TEST(PortableNet, TwoConvolutionsAreTheirFloatSumsToTheBitAcrossRepeatedRows) {
  const int size = 26;
  const Conv first{3, 8, 3, 2, 1}, second{8, 6, 3, 1, 1};
  const auto w1 = random_values(8 * 3 * 9, 11), b1 = random_values(8, 12);
  const auto w2 = random_values(6 * 8 * 9, 13), b2 = random_values(6, 14);
  onnx::ModelProto model = test_models::one_conv(first, w1, b1);
  onnx::GraphProto& graph = *model.mutable_graph();
  graph.mutable_node(0)->set_output(0, "h");
  test_models::add_node(graph, "Relu", {"h"}, "r");
  *graph.add_initializer() = test_models::float_tensor("w2", {6, 8, 3, 3}, w2);
  *graph.add_initializer() = test_models::float_tensor("b2", {6}, b2);
  onnx::NodeProto& conv = test_models::add_node(graph, "Conv", {"r", "w2", "b2"}, "y");
  test_models::add_ints(conv, "kernel_shape", {3, 3});
  test_models::add_ints(conv, "strides", {1, 1});
  test_models::add_ints(conv, "pads", {1, 1, 1, 1});

  auto x = random_values(3 * size * size, 15);
  for (int ch = 0; ch < 3; ++ch) {
    for (int row = 0; row < size; ++row) {
      const int band = row < 7 ? 0 : row >= 19 ? size - 1 : -1;  // rows 0-6 and 19-25 repeat one row
      if (band < 0) continue;
      for (int col = 0; col < size; ++col) x[(ch * size + row) * size + col] = x[(ch * size + band) * size + col];
    }
  }
  const std::vector<float> expected = conv_sums<float>(second, 13, w2, b2, conv_sums<float>(first, size, w1, b1, x, true));
  for (cpu_build::Build build : cpu_build::builds_here()) {
    PortableNet net(PortableNet::FromBytes{}, bytes_of(model), size, build);
    ASSERT_EQ(net.output_shape(), (std::vector<int>{1, 6, 13, 13}));
    const std::vector<float>& y = net.forward(x);
    ASSERT_EQ(y.size(), expected.size());
    EXPECT_EQ(std::memcmp(y.data(), expected.data(), y.size() * sizeof(float)), 0) << cpu_build::build_name(build);
  }
}

// Winograd's F(2 x 2, 3 x 3) as Lavin and Gray write it, in float in the order conv_kernel.hpp
// states: per 2 x 2 tile, V = B^T d B of the padded 4 x 4 patch (B^T d first); U = G g G^T,
// rounded to float; M = the sum from zero over input channels of U V, channel after channel;
// Y = A^T M A (A^T M first), plus the bias. [out_channels][size][size], for stride 1, padding 1.
std::vector<float> winograd_sums(const Conv& c, int size, const std::vector<float>& w, const std::vector<float>& b,
                                 const std::vector<float>& x) {
  constexpr double G[4][3] = {{1, 0, 0}, {0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0, 0, 1}};
  auto input = [&](int ch, int row, int col) {
    const bool inside = row >= 0 && col >= 0 && row < size && col < size;
    return inside ? x[(ch * size + row) * size + col] : 0.f;
  };
  std::vector<float> y(std::size_t(c.out_channels) * size * size);
  for (int ty = 0; ty < size / 2; ++ty) {
    for (int tx = 0; tx < size / 2; ++tx) {
      std::vector<std::array<float, 16>> V(c.in_channels);
      for (int ch = 0; ch < c.in_channels; ++ch) {
        float d[4][4], t[4][4];
        for (int r = 0; r < 4; ++r) {
          for (int q = 0; q < 4; ++q) d[r][q] = input(ch, 2 * ty - 1 + r, 2 * tx - 1 + q);
        }
        for (int q = 0; q < 4; ++q) {
          t[0][q] = d[0][q] - d[2][q], t[1][q] = d[1][q] + d[2][q], t[2][q] = d[2][q] - d[1][q], t[3][q] = d[1][q] - d[3][q];
        }
        for (int r = 0; r < 4; ++r) {
          V[ch][4 * r] = t[r][0] - t[r][2], V[ch][4 * r + 1] = t[r][1] + t[r][2];
          V[ch][4 * r + 2] = t[r][2] - t[r][1], V[ch][4 * r + 3] = t[r][1] - t[r][3];
        }
      }
      for (int m = 0; m < c.out_channels; ++m) {
        float M[4][4] = {};
        for (int ch = 0; ch < c.in_channels; ++ch) {
          const float* g = &w[(std::size_t(m) * c.in_channels + ch) * 9];
          for (int r = 0; r < 4; ++r) {
            for (int q = 0; q < 4; ++q) {
              // U[r][q] = sum over j, k of G[r][j] g[j][k] G[q][k]: nine floats in quarters and
              // halves, exact in double unless their magnitudes lie 2^25 apart (not these
              // weights), so the same in any order.
              double u = 0;
              for (int j = 0; j < 3; ++j) {
                for (int k = 0; k < 3; ++k) u += G[r][j] * G[q][k] * g[j * 3 + k];
              }
              M[r][q] += float(u) * V[ch][4 * r + q];
            }
          }
        }
        for (int r = 0; r < 2; ++r) {
          float u[4];
          for (int q = 0; q < 4; ++q) u[q] = r == 0 ? M[0][q] + M[1][q] + M[2][q] : M[1][q] - M[2][q] - M[3][q];
          y[(std::size_t(m) * size + 2 * ty + r) * size + 2 * tx] = u[0] + u[1] + u[2] + b[m];
          y[(std::size_t(m) * size + 2 * ty + r) * size + 2 * tx + 1] = u[1] - u[2] - u[3] + b[m];
        }
      }
    }
  }
  return y;
}

// A 3 x 3 convolution of stride 1 with an even output is Winograd's transform to the bit, in
// every build, at widths whose bands of tiles end whole and in part.
TEST(PortableNet, AThreeByThreeConvolutionOfStrideOneIsWinogradsTransformToTheBit) {
  const Conv c{3, 21, 3, 1, 1};
  const auto w = random_values(std::size_t(c.out_channels) * c.in_channels * 9, 21);
  const auto b = random_values(c.out_channels, 22);
  for (int size : {8, 12, 22, 36}) {
    const auto x = random_values(std::size_t(c.in_channels) * size * size, 23);
    const std::vector<float> expected = winograd_sums(c, size, w, b, x);
    ASSERT_NE(expected, conv_sums<float>(c, size, w, b, x)) << "the direct sums round otherwise";
    for (cpu_build::Build build : cpu_build::builds_here()) {
      PortableNet net(PortableNet::FromBytes{}, bytes_of(test_models::one_conv(c, w, b)), size, build);
      const std::vector<float>& y = net.forward(x);
      ASSERT_EQ(y.size(), expected.size());
      EXPECT_EQ(std::memcmp(y.data(), expected.data(), y.size() * sizeof(float)), 0)
          << cpu_build::build_name(build) << ", width " << size;
    }
  }
}

// The engine's input is [1, 3, S, S]; the convolution cases take three input channels. Those of
// kernel 3, stride 1 and an even output (sizes 12 and 18) run by Winograd's transform.
TEST(PortableNet, ConvolutionIsTheDirectSumInDouble) {
  const std::vector<std::pair<Conv, int>> cases = {{{3, 16, 3, 2, 1}, 11}, {{3, 5, 1, 1, 0}, 9}, {{3, 37, 3, 1, 1}, 13},
                                                   {{3, 37, 3, 1, 1}, 12}, {{3, 9, 3, 1, 0}, 18},
                                                   {{3, 20, 5, 3, 2}, 10}, {{3, 1, 7, 1, 0}, 7}};
  for (const auto& [c, size] : cases) {
    const auto w = random_values(std::size_t(c.out_channels) * c.in_channels * c.kernel * c.kernel, 1);
    const auto b = random_values(c.out_channels, 2);
    const auto x = random_values(std::size_t(c.in_channels) * size * size, 3);
    const std::vector<double> expected = conv_sums<double>(c, size, w, b, x);
    for (cpu_build::Build build : cpu_build::builds_here()) {
      PortableNet net(PortableNet::FromBytes{}, bytes_of(test_models::one_conv(c, w, b)), size, build);
      const int out = (size + 2 * c.pad - c.kernel) / c.stride + 1;
      ASSERT_EQ(net.output_shape(), (std::vector<int>{1, c.out_channels, out, out}));
      const std::vector<float>& y = net.forward(x);
      double worst = 0;
      for (std::size_t k = 0; k < y.size(); ++k) worst = std::max(worst, std::abs(expected[k] - y[k]));
      EXPECT_LT(worst, 1e-5) << c.out_channels << " channels, kernel " << c.kernel << ", stride " << c.stride;
    }
  }
}

TEST(PortableNet, EveryOperatorDoesWhatItsDefinitionSays) {
  const int size = 8, half = size / 2;
  const onnx::ModelProto model = test_models::every_operator();
  const auto x = random_values(3 * size * size, 4);
  // The model's weights, read back, through the definitions: conv, relu, 2x nearest, x + x,
  // sigmoid, times 0.5, flattened per channel, the flattened block twice along the last axis.
  const auto& w_raw = model.graph().initializer(0).raw_data();
  const auto& b_raw = model.graph().initializer(1).raw_data();
  std::vector<float> w(w_raw.size() / 4), b(b_raw.size() / 4);
  std::memcpy(w.data(), w_raw.data(), w_raw.size());
  std::memcpy(b.data(), b_raw.data(), b_raw.size());
  const std::vector<double> conv = conv_sums<double>({3, 4, 3, 2, 1}, size, w, b, x);
  for (cpu_build::Build build : cpu_build::builds_here()) {
    PortableNet net(PortableNet::FromBytes{}, bytes_of(model), size, build);
    ASSERT_EQ(net.output_shape(), (std::vector<int>{1, 4, 2 * size * size}));
    const std::vector<float>& y = net.forward(x);
    double worst = 0;
    for (int c = 0; c < 4; ++c) {
      for (int k = 0; k < 2 * size * size; ++k) {
        const int pixel = k % (size * size), row = pixel / size, col = pixel % size;
        const double relu = std::max(0.0, conv[(c * half + row / 2) * half + col / 2]);
        const double expected = 0.5 / (1 + std::exp(-2 * relu));
        worst = std::max(worst, std::abs(expected - y[c * 2 * size * size + k]));
      }
    }
    EXPECT_LT(worst, 1e-6);
  }
}

std::vector<float> test_image(int size) {
  std::vector<float> image(3 * std::size_t(size) * size);
  for (std::size_t k = 0; k < image.size(); ++k) image[k] = float((k * 2654435761u) % 256) / 255.f;
  return image;
}

TEST(PortableNet, ItsKernelBuildsGiveBitIdenticalOutputs) {
  const std::vector<cpu_build::Build> builds = cpu_build::builds_here();
  if (builds.size() < 2) GTEST_SKIP() << "only the baseline build runs on this CPU";
  PortableNet baseline(MPCDE_DETECTOR_MODEL, 320, cpu_build::Build::kBaseline);
  const auto image = test_image(320);
  const std::vector<float> a = baseline.forward(image);
  for (std::size_t k = 1; k < builds.size(); ++k) {
    PortableNet wider(MPCDE_DETECTOR_MODEL, 320, builds[k]);
    const std::vector<float>& b = wider.forward(image);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << cpu_build::build_name(builds[k]);
  }
}

// Widths that leave every tail of the kernel's row loop (a block of 8, of 4, single outputs),
// through channel counts that leave a partial block, agree to the bit across the builds; so do
// the even widths' Winograd sums over runs of tiles that leave every tail of theirs.
TEST(PortableNet, ItsKernelBuildsAgreeOnEveryRowTail) {
  const std::vector<cpu_build::Build> builds = cpu_build::builds_here();
  if (builds.size() < 2) GTEST_SKIP() << "only the baseline build runs on this CPU";
  for (int size : {7, 8, 11, 12, 13, 15, 17, 22, 36}) {
    const Conv c{3, 21, 3, 1, 1};
    const auto w = random_values(std::size_t(c.out_channels) * c.in_channels * c.kernel * c.kernel, 5);
    const auto b = random_values(c.out_channels, 6);
    const auto x = random_values(std::size_t(c.in_channels) * size * size, 7);
    const std::string model = bytes_of(test_models::one_conv(c, w, b));
    PortableNet baseline(PortableNet::FromBytes{}, model, size, cpu_build::Build::kBaseline);
    const std::vector<float> a = baseline.forward(x);
    for (std::size_t k = 1; k < builds.size(); ++k) {
      PortableNet wider(PortableNet::FromBytes{}, model, size, builds[k]);
      const std::vector<float>& y = wider.forward(x);
      ASSERT_EQ(a.size(), y.size());
      EXPECT_EQ(std::memcmp(a.data(), y.data(), a.size() * sizeof(float)), 0)
          << cpu_build::build_name(builds[k]) << ", width " << size;
    }
  }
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

// Nets of one model share their plan and, per thread, their frame: taking turns on a thread, or
// running at once on two, each net's output is the lone net's for its input, to the bit.
TEST(PortableNet, NetsOfOneModelInTurnAndOnTwoThreadsGiveTheLoneNetsOutputs) {
  const int size = 320;  // the committed model's
  const auto first = test_image(size);
  std::vector<float> second = first;
  std::reverse(second.begin(), second.end());
  std::vector<float> expected_first, expected_second;
  {
    PortableNet lone(MPCDE_DETECTOR_MODEL, size);
    expected_first = lone.forward(first);
    expected_second = lone.forward(second);
  }
  ASSERT_NE(expected_first, expected_second);
  PortableNet a(MPCDE_DETECTOR_MODEL, size), b(MPCDE_DETECTOR_MODEL, size);
  EXPECT_EQ(a.input_tag(), -1);
  a.input_tag() = 7;  // kept with the thread's input rows, which both nets write
  EXPECT_EQ(b.input_tag(), 7);
  for (int round = 0; round < 2; ++round) {
    EXPECT_EQ(a.forward(first), expected_first);
    EXPECT_EQ(b.forward(second), expected_second);
  }
  std::vector<float> on_thread;
  std::thread other([&] {
    PortableNet c(MPCDE_DETECTOR_MODEL, size);
    EXPECT_EQ(c.input_tag(), -1);  // a frame of its own
    for (int round = 0; round < 20; ++round) on_thread = c.forward(second);
  });
  for (int round = 0; round < 20; ++round) EXPECT_EQ(a.forward(first), expected_first);
  other.join();
  EXPECT_EQ(on_thread, expected_second);
}

std::string load_error(const std::string& bytes, int size = 320) {
  try {
    PortableNet net(PortableNet::FromBytes{}, bytes, size);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PortableNet, RefusesWhatItDoesNotRunSayingWhat) {
  const auto w = random_values(4 * 3 * 9, 1), b = random_values(4, 2);
  EXPECT_NE(load_error(bytes_of(test_models::one_conv({3, 4, 3, 1, 1}, w, b, "MaxPool")))
                .find("operator MaxPool (node 'y') is not one"),
            std::string::npos);

  // The committed model cut short: protobuf finds it truncated.
  std::ifstream in(MPCDE_DETECTOR_MODEL, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(load_error(bytes.substr(0, bytes.size() / 2)), "not a readable ONNX model");

  // Weights whose input channels do not match the image's three.
  const std::string five = bytes_of(test_models::one_conv({5, 4, 3, 1, 1}, random_values(4 * 5 * 9, 1), b));
  EXPECT_NE(load_error(five).find("do not fit input [1, 3, 320, 320]"), std::string::npos) << load_error(five);

  // The committed model at another input size: its decoding constants no longer fit.
  EXPECT_NE(load_error(bytes, 416).find("are neither equal"), std::string::npos) << load_error(bytes, 416);

  // Activations past the engine's limit.
  EXPECT_NE(load_error(bytes, 4096).find("needs more than"), std::string::npos) << load_error(bytes, 4096);

  // Outputs not computed from the image: a weight, the image itself.
  onnx::ModelProto weights_out = test_models::one_conv({3, 4, 3, 1, 1}, w, b);
  weights_out.mutable_graph()->mutable_output(0)->set_name("w");
  EXPECT_NE(load_error(bytes_of(weights_out)).find("output 'w' is a constant"), std::string::npos)
      << load_error(bytes_of(weights_out));
  onnx::ModelProto image_out = test_models::one_conv({3, 4, 3, 1, 1}, w, b);
  image_out.mutable_graph()->mutable_output(0)->set_name("x");
  EXPECT_NE(load_error(bytes_of(image_out)).find("output 'x' is the input itself"), std::string::npos)
      << load_error(bytes_of(image_out));

  // A padding so wide that the padded input would take 1.2 GB, for a strided output of 3 x 3.
  const std::string padded = bytes_of(test_models::one_conv({3, 4, 3, 4096, 5000}, w, b));
  EXPECT_NE(load_error(padded).find("its padded input needs more than"), std::string::npos) << load_error(padded);
}

}  // namespace
}  // namespace mpcde::detector
