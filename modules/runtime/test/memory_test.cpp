#include "mpcde/runtime/memory.hpp"

#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdlib>
#include <cstring>

namespace mpcde {
namespace {

// A 4 MB block, as a frame's buffers are, comes from the heap and stays there once freed.
TEST(ReuseFreedMemory, ABlockOfMegabytesComesFromTheHeapAndStaysThereWhenFreed) {
  reuse_freed_memory();
  constexpr std::size_t kBlock = 4 << 20;
  const std::size_t mapped_before = mallinfo2().hblkhd;
  void* block = std::malloc(kBlock);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBlock);
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before) << "the block was mapped on its own";
  std::free(block);
  EXPECT_GE(mallinfo2().fordblks, kBlock) << "the freed block went back to the kernel";
}

}  // namespace
}  // namespace mpcde
