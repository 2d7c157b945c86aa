// Compiled once per build (mpcde/cpu_build): MPCDE_CPU_BUILD names the function, the build's
// flags pick the instruction set and with it the vector width and the outputs of a row computed
// together (enough independent sums to keep the adders busy). -ffp-contract=off keeps every
// multiply and add apart in all of them.
#include "conv_kernel.hpp"

#include <cstring>

#define MPCDE_CONV_NAME(build) MPCDE_CONV_PASTE(conv_, build)
#define MPCDE_CONV_PASTE(a, b) a##b

namespace mpcde::detector::portable {
namespace {

#if defined(__AVX512F__)
constexpr int kLanes = 16, kPixels = 16;
#elif defined(__AVX2__)
constexpr int kLanes = 8, kPixels = 4;
#else
constexpr int kLanes = 4, kPixels = 4;
#endif

// One vector register: a lane per output channel.
typedef float Lanes __attribute__((vector_size(kLanes * sizeof(float))));
constexpr int kVectors = kChannelBlock / kLanes;
static_assert(kVectors * kLanes == kChannelBlock, "a block is whole vectors");

Lanes load(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// PIXELS neighbouring outputs of one row, for one block of output channels. SX and KW, the
// stride along the row and the kernel's width, are the shape's when 0; when fixed, the taps'
// offsets are constants and the loop over them unrolls (the same arithmetic either way).
template <int PIXELS, int SX, int KW>
void block(const ConvShape& s, const float* input, const float* weights, const float* bias, float* output,
           int channel_block, int y, int x) {
  const int stride_x = SX ? SX : s.stride_x, kernel_width = KW ? KW : s.kernel_width;
  Lanes sum[PIXELS][kVectors];
  for (int p = 0; p < PIXELS; ++p) {
    for (int v = 0; v < kVectors; ++v) sum[p][v] = load(bias + v * kLanes);
  }
  const float* w = weights;
  for (int c = 0; c < s.in_channels; ++c) {
    for (int ky = 0; ky < s.kernel_height; ++ky) {
      const float* row = input + c * s.in_plane + (y * s.stride_y + ky) * s.in_row + x * stride_x;
      for (int kx = 0; kx < kernel_width; ++kx, w += kChannelBlock) {
        Lanes weight[kVectors];
        for (int v = 0; v < kVectors; ++v) weight[v] = load(w + v * kLanes);
        for (int p = 0; p < PIXELS; ++p) {
          const float x_in = row[p * stride_x + kx];
          for (int v = 0; v < kVectors; ++v) sum[p][v] += weight[v] * x_in;
        }
      }
    }
  }
  const int first = channel_block * kChannelBlock;
  for (int j = 0; j < kChannelBlock && first + j < s.out_channels; ++j) {
    float* out = output + (first + j) * s.out_plane + y * s.out_row + x;
    for (int p = 0; p < PIXELS; ++p) {
      const float value = sum[p][j / kLanes][j % kLanes];
      out[p] = !s.relu || value > 0 ? value : 0.f;
    }
  }
}

// The outputs of row Y from X on, in blocks of PIXELS, then of halves of it down to one: the
// narrow rows of a network's deep layers would otherwise go one output at a time.
template <int PIXELS, int SX, int KW>
void row_outputs(const ConvShape& s, const float* input, const float* weights, const float* bias, float* output,
         int channel_block, int y, int x) {
  for (; x + PIXELS <= s.out_width; x += PIXELS) block<PIXELS, SX, KW>(s, input, weights, bias, output, channel_block, y, x);
  if constexpr (PIXELS > 1) row_outputs<PIXELS / 2, SX, KW>(s, input, weights, bias, output, channel_block, y, x);
}

template <int SX, int KW>
void rows(const ConvShape& s, const float* input, const float* weights, const float* bias, float* output,
          int row_begin, int row_end) {
  const int blocks = (s.out_channels + kChannelBlock - 1) / kChannelBlock;
  const long block_weights = long(s.in_channels) * s.kernel_height * s.kernel_width * kChannelBlock;
  for (int b = 0; b < blocks; ++b) {
    const float* w = weights + b * block_weights;
    const float* bias_b = bias + b * kChannelBlock;
    for (int y = row_begin; y < row_end; ++y) row_outputs<kPixels, SX, KW>(s, input, w, bias_b, output, b, y, 0);
  }
}

}  // namespace

// The strides and widths of plain conv nets get their own unrolled code.
void MPCDE_CONV_NAME(MPCDE_CPU_BUILD)(const ConvShape& s, const float* input, const float* weights, const float* bias,
                       float* output, int row_begin, int row_end) {
  if (s.kernel_width == 3 && s.stride_x == 1) return rows<1, 3>(s, input, weights, bias, output, row_begin, row_end);
  if (s.kernel_width == 3 && s.stride_x == 2) return rows<2, 3>(s, input, weights, bias, output, row_begin, row_end);
  if (s.kernel_width == 1 && s.stride_x == 1) return rows<1, 1>(s, input, weights, bias, output, row_begin, row_end);
  rows<0, 0>(s, input, weights, bias, output, row_begin, row_end);
}

}  // namespace mpcde::detector::portable
