// Files a run leaves that others trust as complete.
#pragma once

#include <string>

namespace mpcde::sim {

// Writes TEXT to PATH through PATH.part.PID and a rename: a reader finds the old file, the new one
// or none, never a part (a run killed mid-write leaves only the .part), and processes writing one
// PATH at once (shards of a batch in one folder) leave one of their files whole. Throws
// std::runtime_error.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace mpcde::sim
