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
};

// input: [in_channels][in_height][in_width], already padded. weights: per block of
// kChannelBlock output channels, [in_channels][kernel_height][kernel_width][kChannelBlock]
// (zeros past out_channels). bias: out_channels rounded up to the block. output:
// [out_channels][out_height][out_width].
using ConvKernel = void (*)(const ConvShape& shape, const float* input, const float* weights,
                            const float* bias, float* output);

void conv_baseline(const ConvShape&, const float*, const float*, const float*, float*);
void conv_avx2(const ConvShape&, const float*, const float*, const float*, float*);
void conv_avx512(const ConvShape&, const float*, const float*, const float*, float*);

}  // namespace mpcde::detector::portable
