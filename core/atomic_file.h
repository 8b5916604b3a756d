#pragma once
// Files that appear whole or not at all: written beside their final name, then renamed into
// place, so a killed process or a full disk never leaves a half-written file under that name.

#include <cstddef>
#include <string>

namespace maskfarm {

// Where to write `path` before renaming it into place: unique per process (concurrent writers of
// the same file must not share one), with the extension kept last (it tells OpenCV the format).
std::string PartialPath(const std::string& path);

// Writes `size` bytes (or `bytes`) to PartialPath(path) and renames it to `path`. Throws
// std::runtime_error "<path>: cannot write (disk full?)", leaving no partial file behind.
void WriteFileAtomically(const std::string& path, const void* data, size_t size);
void WriteFileAtomically(const std::string& path, const std::string& bytes);

// Renames a finished PartialPath(path) to `path`.
void CommitPartial(const std::string& partial, const std::string& path);

}  // namespace maskfarm
