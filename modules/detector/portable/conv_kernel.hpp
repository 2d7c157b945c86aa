// The convolution at the heart of the portable engine, built once per instruction set from one
// source (conv_kernel.cpp). A direct sum's output is the bias plus its products added one at a
// time in the order input channel, kernel row, kernel column; Winograd's (below) is a fixed
// sequence of transforms and sums; with no fused multiply-add in either. The builds differ in
// vector width only, which changes how many outputs are computed at once, never the arithmetic
// of one, so their results are bit-identical.
#pragma once

namespace mpcde::detector::portable {

// Output channels are computed in blocks of this many; weights and bias are packed to match.
constexpr int kChannelBlock = 16;

struct ConvShape {
  int in_channels = 0;
  int in_height = 0, in_width = 0;  // of the zero-padded input
  int out_channels = 0;
  int out_height = 0, out_width = 0;
  int kernel_height = 0, kernel_width = 0;
  int stride_y = 1, stride_x = 1;
  // Floats from one row, and from one channel's plane, to the next: a plane may lie inside a
  // larger one, with a zero margin that the next convolution reads as its padding.
  long in_row = 0, in_plane = 0, out_row = 0, out_plane = 0;
  bool relu = false;  // stores max(0, sum) as ONNX's Relu does (x > 0 ? x : 0)
};

// Output rows [row_begin, row_end) of the convolution. input: [in_channels] planes of
// [in_height][in_width], already padded. weights: per block of kChannelBlock output channels,
// [in_channels][kernel_height][kernel_width][kChannelBlock] (zeros past out_channels). bias:
// out_channels rounded up to the block. output: [out_channels] planes of [out_height][out_width].
using ConvKernel = void (*)(const ConvShape& shape, const float* input, const float* weights,
                            const float* bias, float* output, int row_begin, int row_end);

// Winograd's F(2 x 2, 3 x 3) for a 3 x 3 convolution of stride 1 and an even output (Lavin and
// Gray, 2016): each 2 x 2 tile of outputs from the 4 x 4 patch of input under it, by 16 sums
// over input channels of products of transformed values, 16 products per tile and channel pair
// where the direct sum takes 36.
//
// The transformed values and their sums hold a channel's tiles row by row, each row of tiles
// followed by one whose outputs are never stored (so that the loops along them run the whole
// plane at once), in a run of a multiple of kTileRun floats, so that every build's vectors fill
// it.
//
// The helpers here are static: an inline function of external linkage that a build's file did
// not inline would be emitted there in its instructions, and the linker would pick one copy for
// the callers of every build (cpu_build's check_shared_code.sh keeps the builds' objects free of
// such code).
constexpr int kTileRun = 16;
static inline int tile_pitch(const ConvShape& shape) { return shape.out_width / 2 + 1; }
static inline long tile_run(const ConvShape& shape) {
  const long tiles = long(shape.out_height / 2) * tile_pitch(shape);
  return (tiles + kTileRun - 1) / kTileRun * kTileRun;
}
// The floats of the scratch winograd_input and winograd_output take (the caller's: the builds'
// code allocates nothing).
static inline long winograd_input_scratch(const ConvShape& shape) {
  return 4 * (long(shape.out_height / 2) * 2 * tile_pitch(shape) + 2);
}
static inline long winograd_output_scratch(const ConvShape& shape) {
  return 8 * long(shape.out_height / 2) * tile_pitch(shape);
}

// winograd_input: V = B^T d B of every tile's 4 x 4 patch d, B^T d first, with
// B^T = [1 0 -1 0; 0 1 1 0; 0 -1 1 0; 0 1 0 -1]. input: as `conv` reads it (shape's strides,
// padded); transformed: 16 planes of [in_channels][tile_run], `plane` floats apart; scratch:
// winograd_input_scratch(shape) floats.
using WinogradInput = void (*)(const ConvShape& shape, const float* input, float* transformed, long plane,
                               float* scratch);
// winograd_sums: for each of the 16 planes k and each tile t of the run, products[k][m][t] = the
// sum over input channels c, in their order from zero, of weights[k][m][c] * transformed[k][c][t]
// (weights: 16 planes of [out_channels][in_channels]).
using WinogradSums = void (*)(const ConvShape& shape, const float* transformed, long transformed_plane,
                              const float* weights, float* products, long products_plane);
// winograd_output: each tile's Y = A^T M A, A^T M first, with A^T = [1 1 1 0; 0 1 -1 -1], plus
// the bias, then shape.relu. products: 16 planes of [out_channels][tile_run], `plane` floats
// apart; output as `conv` writes it; scratch: winograd_output_scratch(shape) floats.
using WinogradOutput = void (*)(const ConvShape& shape, const float* products, long plane, const float* bias,
                                float* output, float* scratch);

// One build's kernels; each element of their outputs is the same arithmetic in every build.
struct Kernels {
  ConvKernel conv;
  WinogradInput winograd_input;
  WinogradSums winograd_sums;
  WinogradOutput winograd_output;
};

extern const Kernels kernels_baseline, kernels_avx2, kernels_avx512;

}  // namespace mpcde::detector::portable
