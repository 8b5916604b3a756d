#include "core/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

std::string PartialPath(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() /
          (p.stem().string() + ".partial-" + std::to_string(::getpid()) + p.extension().string()))
      .string();
}

void WriteFileAtomically(const std::string& path, const void* data, size_t size) {
  const std::string partial = PartialPath(path);
  std::ofstream out(partial, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw std::runtime_error(path + ": cannot write (disk full?)");
  }
  CommitPartial(partial, path);
}

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  WriteFileAtomically(path, bytes.data(), bytes.size());
}

void CommitPartial(const std::string& partial, const std::string& path) {
  std::error_code error;
  fs::rename(partial, path, error);
  if (error) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw std::runtime_error(path + ": cannot move into place: " + error.message());
  }
}

}  // namespace maskfarm
