#include "core/content_hash.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace maskfarm {

namespace {

uint64_t Mix(uint64_t h, uint64_t word) {
  h ^= word * 0x9e3779b97f4a7c15ULL;
  h = (h << 31) | (h >> 33);
  return h * 0xbf58476d1ce4e5b9ULL;
}

}  // namespace

void ContentHash::Add(const void* data, size_t size) {
  // Eight bytes at a time, then the tail byte by byte: the digest depends on how bytes are split
  // into calls, so a file always goes through AddFile, and files are combined by their digests.
  const auto* bytes = static_cast<const unsigned char*>(data);
  size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    uint64_t word;
    std::memcpy(&word, bytes + i, 8);
    state_ = Mix(state_, word);
  }
  for (; i < size; ++i) state_ = Mix(state_, bytes[i] | 0x100ULL);
  length_ += size;
}

void ContentHash::AddFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    Add(buffer.data(), static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error(path + ": read error");
}

uint64_t ContentHash::Digest() const {
  uint64_t h = Mix(state_, length_);
  h ^= h >> 29;
  h *= 0x94d049bb133111ebULL;
  return h ^ (h >> 32);
}

std::string ContentHash::Hex() const {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(Digest()));
  return text;
}

}  // namespace maskfarm
