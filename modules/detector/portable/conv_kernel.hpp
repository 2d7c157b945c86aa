// The convolution at the heart of the portable engine, built once per instruction set from one
// source (conv_kernel.cpp). Every output is the bias plus its products added one at a time in
// the order input channel, kernel row, kernel column, with no fused multiply-add: the builds
// differ in vector width only, which changes how many outputs are computed at once, never the
// arithmetic of one, so their results are bit-identical.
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

void conv_baseline(const ConvShape&, const float*, const float*, const float*, float*, int, int);
void conv_avx2(const ConvShape&, const float*, const float*, const float*, float*, int, int);
void conv_avx512(const ConvShape&, const float*, const float*, const float*, float*, int, int);

}  // namespace mpcde::detector::portable
