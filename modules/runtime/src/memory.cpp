#include "mpcde/runtime/memory.hpp"

#include <malloc.h>

namespace mpcde {

void reuse_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest: blocks below it come from the heap
  mallopt(M_TRIM_THRESHOLD, 256 << 20);  // free memory at the heap's top kept up to this much
}

}  // namespace mpcde
