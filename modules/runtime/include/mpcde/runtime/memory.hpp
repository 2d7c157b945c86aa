// How a process of the pipeline keeps the memory it frees.
#pragma once

namespace mpcde {

// Keeps freed memory in the process for the next allocation. Each message brings buffers of
// hundreds of kB (images, maps, the detector's activations); by default glibc maps each such block
// afresh, returns it to the kernel when freed and returns the heap's free top as well, so that
// every message pays page faults again. Called first thing by each process's main.
void reuse_freed_memory();

}  // namespace mpcde
