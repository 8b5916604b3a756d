#pragma once
// A fast, stable 64-bit digest of bytes (files, text): what tells that input data changed. Not
// cryptographic; the same bytes give the same digest on every machine and build.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace maskfarm {

class ContentHash {
 public:
  void Add(const void* data, size_t size);
  void Add(std::string_view text) { Add(text.data(), text.size()); }
  void Add(uint64_t value) { Add(&value, sizeof value); }
  // Streams the whole file in; throws std::runtime_error naming it when it cannot be read.
  void AddFile(const std::string& path);
  uint64_t Digest() const;
  std::string Hex() const;  // 16 hex digits

 private:
  uint64_t state_ = 0x243f6a8885a308d3ULL;
  uint64_t length_ = 0;
};

}  // namespace maskfarm
