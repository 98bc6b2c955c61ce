// Atomic file output: every output file is written to a temporary name in the same
// folder and renamed over the final name only when complete, so an interrupted run
// never leaves a half-written file that looks complete.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace inspectmap {

class AtomicFileWriter {
 public:
  // Opens "<path>.tmp-<pid>" for writing; creates parent folders. Throws RuntimeError
  // if it cannot.
  explicit AtomicFileWriter(const std::filesystem::path& path, bool binary = false);
  // Removes the temporary file unless Commit() succeeded.
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::ostream& stream() { return stream_; }
  // Flushes, closes and renames onto the final path. Throws RuntimeError on failure.
  void Commit();

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

// An output folder that appears complete or not at all: everything is written into
// "<path>.tmp-<pid>", which Commit() renames onto `path`. A folder that already
// exists and is not empty is an InputError unless `replace` is set, in which case
// Commit() replaces it.
class AtomicOutputDir {
 public:
  AtomicOutputDir(const std::filesystem::path& path, bool replace);
  // Removes the temporary folder unless Commit() succeeded.
  ~AtomicOutputDir();
  AtomicOutputDir(const AtomicOutputDir&) = delete;
  AtomicOutputDir& operator=(const AtomicOutputDir&) = delete;

  // Where to write now.
  const std::filesystem::path& temp_path() const { return temp_path_; }
  const std::filesystem::path& path() const { return path_; }
  // Renames the temporary folder onto path(). Throws RuntimeError on failure.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  bool committed_ = false;
};

// Writes `content` to `path` atomically.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& content);

}  // namespace inspectmap
