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
constexpr int kLanes = 16, kPixels = 16, kRegisters = 32;
#elif defined(__AVX2__)
constexpr int kLanes = 8, kPixels = 6, kRegisters = 16;  // 12 sums and 2 weights
#else
constexpr int kLanes = 4, kPixels = 4, kRegisters = 16;
#endif

// One vector register: a lane per output channel.
typedef float Lanes __attribute__((vector_size(kLanes * sizeof(float))));
constexpr int kVectors = kChannelBlock / kLanes;
static_assert(kVectors * kLanes == kChannelBlock, "a block is whole vectors");
static_assert(kPixels > 1, "a row's tail is in pieces of kPixels / 2 and less");

// Blocks of channels computed together for PIXELS outputs: as many sums as a full piece of
// kPixels has, while the sums and the weights fit the vector registers with two to spare.
constexpr int blocks_together(int pixels) {
  int blocks = kPixels / pixels;
  while (blocks > 1 && blocks * kVectors * (pixels + 1) > kRegisters - 2) blocks /= 2;
  return blocks;
}

Lanes load(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// PIXELS neighbouring outputs of one row for BLOCKS blocks of output channels from `first_block`
// on. SX and KW, the stride along the row and the kernel's width, are the shape's when 0; when
// fixed, the taps' offsets are constants and the loop over them unrolls (the same arithmetic
// either way).
template <int PIXELS, int BLOCKS, int SX, int KW>
void block(const ConvShape& s, const float* input, const float* weights, const float* bias, float* output,
           int first_block, int y, int x) {
  const int stride_x = SX ? SX : s.stride_x, kernel_width = KW ? KW : s.kernel_width;
  const long block_weights = long(s.in_channels) * s.kernel_height * kernel_width * kChannelBlock;
  Lanes sum[BLOCKS][PIXELS][kVectors];
  for (int b = 0; b < BLOCKS; ++b) {
    for (int p = 0; p < PIXELS; ++p) {
      for (int v = 0; v < kVectors; ++v) sum[b][p][v] = load(bias + (first_block + b) * kChannelBlock + v * kLanes);
    }
  }
  const float* w = weights + first_block * block_weights;
  for (int c = 0; c < s.in_channels; ++c) {
    for (int ky = 0; ky < s.kernel_height; ++ky) {
      const float* row = input + c * s.in_plane + (y * s.stride_y + ky) * s.in_row + x * stride_x;
      for (int kx = 0; kx < kernel_width; ++kx, w += kChannelBlock) {
        Lanes weight[BLOCKS][kVectors];
        for (int b = 0; b < BLOCKS; ++b) {
          for (int v = 0; v < kVectors; ++v) weight[b][v] = load(w + b * block_weights + v * kLanes);
        }
        for (int p = 0; p < PIXELS; ++p) {
          const float x_in = row[p * stride_x + kx];
          for (int b = 0; b < BLOCKS; ++b) {
            for (int v = 0; v < kVectors; ++v) sum[b][p][v] += weight[b][v] * x_in;
          }
        }
      }
    }
  }
  for (int b = 0; b < BLOCKS; ++b) {
    const int first = (first_block + b) * kChannelBlock;
    for (int j = 0; j < kChannelBlock && first + j < s.out_channels; ++j) {
      float* out = output + (first + j) * s.out_plane + y * s.out_row + x;
      for (int p = 0; p < PIXELS; ++p) {
        const float value = sum[b][p][j / kLanes][j % kLanes];
        out[p] = !s.relu || value > 0 ? value : 0.f;
      }
    }
  }
}

// PIXELS outputs at (y, x) for every block of channels from `first_block` on, BLOCKS at a time,
// then halves of BLOCKS.
template <int PIXELS, int BLOCKS, int SX, int KW>
void blocks_from(const ConvShape& s, const float* input, const float* weights, const float* bias, float* output,
                 int first_block, int y, int x) {
  const int blocks = (s.out_channels + kChannelBlock - 1) / kChannelBlock;
  for (; first_block + BLOCKS <= blocks; first_block += BLOCKS) {
    block<PIXELS, BLOCKS, SX, KW>(s, input, weights, bias, output, first_block, y, x);
  }
  if constexpr (BLOCKS > 1) blocks_from<PIXELS, BLOCKS / 2, SX, KW>(s, input, weights, bias, output, first_block, y, x);
}

// The last outputs of row Y from X on, fewer than kPixels: in as many pieces of PIXELS as fit,
// then of half of it, each for several blocks of channels at once, so that as many sums as a
// full piece has keep the adders busy in the narrow rows of a network's deep layers.
template <int PIXELS, int SX, int KW>
void row_tail(const ConvShape& s, const float* input, const float* weights, const float* bias, float* output, int y,
              int x) {
  for (; x + PIXELS <= s.out_width; x += PIXELS) {
    blocks_from<PIXELS, blocks_together(PIXELS), SX, KW>(s, input, weights, bias, output, 0, y, x);
  }
  if constexpr (PIXELS > 1) row_tail<PIXELS / 2, SX, KW>(s, input, weights, bias, output, y, x);
}

template <int SX, int KW>
void rows(const ConvShape& s, const float* input, const float* weights, const float* bias, float* output,
          int row_begin, int row_end) {
  const int blocks = (s.out_channels + kChannelBlock - 1) / kChannelBlock;
  const int tail = s.out_width - s.out_width % kPixels;
  for (int b = 0; b < blocks; ++b) {
    for (int y = row_begin; y < row_end; ++y) {
      for (int x = 0; x < tail; x += kPixels) block<kPixels, 1, SX, KW>(s, input, weights, bias, output, b, y, x);
    }
  }
  for (int y = row_begin; y < row_end; ++y) row_tail<kPixels / 2, SX, KW>(s, input, weights, bias, output, y, tail);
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
