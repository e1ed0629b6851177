// core/base/atomic_file.h: write a file so that readers see the old or the new
// contents, never a mix: write a temporary file beside it, fsync, rename over
// the target, fsync the folder. On any failure the target is untouched and
// the temporary file is removed. After a success, temporary files of the same
// target left by writers that were killed (whose process is gone) are removed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace saae {

// Throws saae::Error naming the path and the system's reason on failure.
void write_file_atomic(const std::string& path, std::string_view bytes);

// A file too large to hold in memory, written in pieces at any offset and
// read back while it is being made, with the guarantee above: the target
// appears whole on commit() or not at all (the destructor of an uncommitted
// writer removes its temporary). Every method throws saae::Error naming the
// target path and the system's reason.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write_at(std::uint64_t offset, std::string_view bytes);
  void read_at(std::uint64_t offset, char* out, std::size_t n) const;
  // fsync, rename over the target, fsync the folder.
  void commit();

 private:
  std::string path_, tmp_;
  int fd_ = -1;
};

// Reads a whole file; throws saae::Error naming the path if it cannot.
std::string read_file(const std::string& path);

}  // namespace saae
