// Writing a file so that readers never see a partial one: a temporary file beside it
// (PATH.tmp.PID), flushed, then renamed over the target. Temporary files of earlier
// writers that were killed (their process gone) are removed first.
#pragma once
#include <string>
#include <string_view>

namespace kinedex {

// Throws InputError naming the path on failure; the target is then left as it was.
void write_file_atomic(const std::string& path, std::string_view data);

}  // namespace kinedex
