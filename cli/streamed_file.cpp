#include "streamed_file.hpp"

#include <stdexcept>
#include <system_error>

namespace relsafe::cli {

StreamedFile::StreamedFile(std::filesystem::path path) : path_(std::move(path)), tmp_(path_.string() + ".tmp") {
  out_.open(tmp_, std::ios::binary);
  if (!out_) throw std::runtime_error("cannot write " + tmp_.string());
}

StreamedFile::~StreamedFile() {
  if (closed_) return;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void StreamedFile::close() {
  if (closed_) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw std::runtime_error("cannot write " + tmp_.string());
  std::filesystem::rename(tmp_, path_);
  closed_ = true;
}

}  // namespace relsafe::cli
