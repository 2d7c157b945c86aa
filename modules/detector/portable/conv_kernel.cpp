// Compiled once per build (mpcde/cpu_build): MPCDE_CPU_BUILD names its Kernels, the build's
// flags pick the instruction set and with it the vector width and the outputs of a row computed
// together (enough independent sums to keep the adders busy). -ffp-contract=off keeps every
// multiply and add apart in all of them.
#include "conv_kernel.hpp"

#include <cstring>

#define MPCDE_CONV_NAME(build) MPCDE_CONV_PASTE(kernels_, build)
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

// The strides and widths of plain conv nets get their own unrolled code.
void conv(const ConvShape& s, const float* input, const float* weights, const float* bias, float* output,
          int row_begin, int row_end) {
  if (s.kernel_width == 3 && s.stride_x == 1) return rows<1, 3>(s, input, weights, bias, output, row_begin, row_end);
  if (s.kernel_width == 3 && s.stride_x == 2) return rows<2, 3>(s, input, weights, bias, output, row_begin, row_end);
  if (s.kernel_width == 1 && s.stride_x == 1) return rows<1, 1>(s, input, weights, bias, output, row_begin, row_end);
  rows<0, 0>(s, input, weights, bias, output, row_begin, row_end);
}

// The loops run along a row or a plane, so that the compiler vectorises them at the build's
// width.
void winograd_input(const ConvShape& s, const float* input, float* transformed, long plane, float* scratch) {
  const int tiles_y = s.out_height / 2, pitch = tile_pitch(s), width = 2 * pitch;  // width: the patches' columns
  const long run = tile_run(s), tiles = long(tiles_y) * pitch;
  // B^T d: four rows of the patches' columns, each with 2 columns past the last tile, which the
  // unstored tile at the end reads (zeros, not whatever the scratch held: no denormals).
  const long row_plane = long(tiles_y) * width + 2;
  for (int r = 1; r <= 4; ++r) scratch[r * row_plane - 2] = scratch[r * row_plane - 1] = 0;
  for (int c = 0; c < s.in_channels; ++c) {
    float* __restrict t0 = scratch;
    float* __restrict t1 = t0 + row_plane;
    float* __restrict t2 = t1 + row_plane;
    float* __restrict t3 = t2 + row_plane;
    for (int ty = 0; ty < tiles_y; ++ty) {  // a row of tiles at a time
      const float* __restrict d0 = input + c * s.in_plane + 2 * ty * s.in_row;
      const float* __restrict d1 = d0 + s.in_row;
      const float* __restrict d2 = d1 + s.in_row;
      const float* __restrict d3 = d2 + s.in_row;
      const int at = ty * width;
      for (int x = 0; x < width; ++x) {
        t0[at + x] = d0[x] - d2[x], t1[at + x] = d1[x] + d2[x], t2[at + x] = d2[x] - d1[x], t3[at + x] = d1[x] - d3[x];
      }
    }
    const float* rows[4] = {t0, t1, t2, t3};
    for (int r = 0; r < 4; ++r) {  // times B, the whole plane at once
      const float* __restrict t = rows[r];
      float* __restrict v0 = transformed + (4 * r) * plane + c * run;
      float* __restrict v1 = v0 + plane;
      float* __restrict v2 = v1 + plane;
      float* __restrict v3 = v2 + plane;
      for (long i = 0; i < tiles; ++i) {
        const float a = t[2 * i], b = t[2 * i + 1], e = t[2 * i + 2], f = t[2 * i + 3];
        v0[i] = a - e, v1[i] = b + e, v2[i] = e - b, v3[i] = b - f;
      }
    }
  }
}

// Output channels of one plane computed together, each for several vectors of tiles: as many
// sums as the registers hold with the inputs and a weight.
#if defined(__AVX512F__)
constexpr int kSumChannels = 8, kSumVectors = 3;
#else
constexpr int kSumChannels = 4, kSumVectors = 3;
#endif
static_assert(kSumChannels * kSumVectors + kSumVectors + 1 <= kRegisters, "the sums fit the registers");

// The sums of CHANNELS output channels from `m` on for the VECTORS * kLanes tiles from `t` on.
template <int CHANNELS, int VECTORS>
void tile_sums(int in_channels, long run, const float* v, const float* w, float* p, int m, long t) {
  Lanes sum[CHANNELS][VECTORS] = {};
  for (int c = 0; c < in_channels; ++c) {
    Lanes x[VECTORS];
    for (int k = 0; k < VECTORS; ++k) x[k] = load(v + c * run + t + k * kLanes);
    for (int r = 0; r < CHANNELS; ++r) {
      const float weight = w[long(m + r) * in_channels + c];
      for (int k = 0; k < VECTORS; ++k) sum[r][k] += weight * x[k];
    }
  }
  for (int r = 0; r < CHANNELS; ++r) {
    for (int k = 0; k < VECTORS; ++k) std::memcpy(p + (m + r) * run + t + k * kLanes, &sum[r][k], sizeof(Lanes));
  }
}

// Output channels from `m` on, CHANNELS at a time, then fewer.
template <int CHANNELS, int VECTORS>
void channels_from(int in_channels, int out_channels, long run, const float* v, const float* w, float* p, int m,
                   long t) {
  for (; m + CHANNELS <= out_channels; m += CHANNELS) tile_sums<CHANNELS, VECTORS>(in_channels, run, v, w, p, m, t);
  if constexpr (CHANNELS > 1) channels_from<CHANNELS / 2, VECTORS>(in_channels, out_channels, run, v, w, p, m, t);
}

// Tiles from `t` on, VECTORS vectors at a time, then fewer.
template <int VECTORS>
void tiles_from(int in_channels, int out_channels, long run, const float* v, const float* w, float* p, long t) {
  for (; t + VECTORS * kLanes <= run; t += VECTORS * kLanes) {
    channels_from<kSumChannels, VECTORS>(in_channels, out_channels, run, v, w, p, 0, t);
  }
  if constexpr (VECTORS > 1) tiles_from<VECTORS - 1>(in_channels, out_channels, run, v, w, p, t);
}

void winograd_sums(const ConvShape& s, const float* transformed, long transformed_plane, const float* weights,
                   float* products, long products_plane) {
  const long run = tile_run(s);
  const long weights_plane = long(s.out_channels) * s.in_channels;
  for (int k = 0; k < 16; ++k) {
    tiles_from<kSumVectors>(s.in_channels, s.out_channels, run, transformed + k * transformed_plane,
                            weights + k * weights_plane, products + k * products_plane, 0);
  }
}

void winograd_output(const ConvShape& s, const float* products, long plane, const float* bias, float* output,
                     float* scratch) {
  const int tiles_y = s.out_height / 2, tiles_x = s.out_width / 2, pitch = tile_pitch(s);
  const long run = tile_run(s), tiles = long(tiles_y) * pitch;
  for (int m = 0; m < s.out_channels; ++m) {
    const float b = bias[m];
    const float* p = products + m * run;
    for (int q = 0; q < 4; ++q) {  // A^T m, the whole plane at once
      const float* __restrict m0 = p + q * plane;
      const float* __restrict m1 = m0 + 4 * plane;
      const float* __restrict m2 = m1 + 4 * plane;
      const float* __restrict m3 = m2 + 4 * plane;
      float* __restrict top = scratch + q * tiles;
      float* __restrict bottom = top + 4 * tiles;
      for (long i = 0; i < tiles; ++i) top[i] = m0[i] + m1[i] + m2[i], bottom[i] = m1[i] - m2[i] - m3[i];
    }
    for (int r = 0; r < 2; ++r) {  // times A, a row of tiles at a time
      for (int ty = 0; ty < tiles_y; ++ty) {
        const float* __restrict u0 = scratch + 4 * r * tiles + ty * pitch;
        const float* __restrict u1 = u0 + tiles;
        const float* __restrict u2 = u1 + tiles;
        const float* __restrict u3 = u2 + tiles;
        float* __restrict y = output + m * s.out_plane + (2 * ty + r) * s.out_row;
        for (int tx = 0; tx < tiles_x; ++tx) {
          const float left = u0[tx] + u1[tx] + u2[tx] + b, right = u1[tx] - u2[tx] - u3[tx] + b;
          y[2 * tx] = !s.relu || left > 0 ? left : 0.f;
          y[2 * tx + 1] = !s.relu || right > 0 ? right : 0.f;
        }
      }
    }
  }
}

}  // namespace

const Kernels MPCDE_CONV_NAME(MPCDE_CPU_BUILD) = {conv, winograd_input, winograd_sums, winograd_output};

}  // namespace mpcde::detector::portable
