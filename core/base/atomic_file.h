// core/base/atomic_file.h: write a file so that readers see the old or the new
// contents, never a mix: write a temporary file beside it, fsync, rename over
// the target, fsync the folder. On any failure the target is untouched and
// the temporary file is removed. After a success, temporary files of the same
// target left by writers that were killed (whose process is gone) are removed.
#pragma once

#include <string>
#include <string_view>

namespace saae {

// Throws saae::Error naming the path and the system's reason on failure.
void write_file_atomic(const std::string& path, std::string_view bytes);

// Reads a whole file; throws saae::Error naming the path if it cannot.
std::string read_file(const std::string& path);

}  // namespace saae
