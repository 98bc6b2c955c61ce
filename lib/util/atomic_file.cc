#include "util/atomic_file.h"

#include <unistd.h>

#include "util/error.h"

namespace inspectmap {

AtomicFileWriter::AtomicFileWriter(const std::filesystem::path& path, bool binary) : path_(path) {
  temp_path_ = path;
  temp_path_ += ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  stream_.open(temp_path_, binary ? std::ios::out | std::ios::binary | std::ios::trunc
                                  : std::ios::out | std::ios::trunc);
  if (!stream_) throw RuntimeError("cannot write " + temp_path_.string());
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) {
    stream_.close();
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);
  }
}

void AtomicFileWriter::Commit() {
  stream_.flush();
  const bool ok = static_cast<bool>(stream_);
  stream_.close();
  if (!ok) throw RuntimeError("error while writing " + temp_path_.string());
  std::error_code ec;
  std::filesystem::rename(temp_path_, path_, ec);
  if (ec) throw RuntimeError("cannot rename " + temp_path_.string() + " to " + path_.string() +
                             ": " + ec.message());
  committed_ = true;
}

AtomicOutputDir::AtomicOutputDir(const std::filesystem::path& path, bool replace) : path_(path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    if (!std::filesystem::is_directory(path, ec))
      throw InputError(path.string(), 0, "output path exists and is not a folder");
    if (!replace && !std::filesystem::is_empty(path, ec))
      throw InputError(path.string(), 0,
                       "output folder exists and is not empty (pass --force to replace it)");
  }
  temp_path_ = path;
  temp_path_ += ".tmp-" + std::to_string(::getpid());
  std::filesystem::remove_all(temp_path_, ec);
  std::filesystem::create_directories(temp_path_, ec);
  if (ec) throw RuntimeError("cannot create " + temp_path_.string() + ": " + ec.message());
}

AtomicOutputDir::~AtomicOutputDir() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove_all(temp_path_, ec);
  }
}

void AtomicOutputDir::Commit() {
  std::error_code ec;
  if (std::filesystem::exists(path_, ec)) std::filesystem::remove_all(path_, ec);
  if (ec) throw RuntimeError("cannot replace " + path_.string() + ": " + ec.message());
  std::filesystem::rename(temp_path_, path_, ec);
  if (ec)
    throw RuntimeError("cannot rename " + temp_path_.string() + " to " + path_.string() + ": " +
                       ec.message());
  committed_ = true;
}

void WriteFileAtomic(const std::filesystem::path& path, const std::string& content) {
  AtomicFileWriter writer(path);
  writer.stream() << content;
  writer.Commit();
}

}  // namespace inspectmap
