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

void WriteFileAtomic(const std::filesystem::path& path, const std::string& content) {
  AtomicFileWriter writer(path);
  writer.stream() << content;
  writer.Commit();
}

}  // namespace inspectmap
