#include "dataset/palette_png.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

namespace maskfarm {

namespace {

uint32_t BigEndian32(const unsigned char* bytes) {
  return (uint32_t{bytes[0]} << 24) | (uint32_t{bytes[1]} << 16) | (uint32_t{bytes[2]} << 8) | bytes[3];
}

}  // namespace

// A PNG is its 8-byte signature, then chunks (length, type, data, CRC); IHDR comes first and
// holds the colour type at data byte 9, PLTE comes before the image data. Only those two are read.
std::optional<std::vector<cv::Vec3b>> ReadPngPalette(const std::string& path) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::ifstream in(path, std::ios::binary);
  std::array<unsigned char, 8> signature{};
  if (!in.read(reinterpret_cast<char*>(signature.data()), 8) ||
      std::memcmp(signature.data(), kSignature, 8) != 0) {
    return std::nullopt;
  }
  bool indexed = false;
  while (in) {
    unsigned char header[8];
    if (!in.read(reinterpret_cast<char*>(header), 8)) break;
    const uint32_t length = BigEndian32(header);
    const std::string type(reinterpret_cast<char*>(header + 4), 4);
    if (type == "IDAT" || type == "IEND" || length > (1u << 24)) break;
    std::vector<unsigned char> data(length);
    if (!in.read(reinterpret_cast<char*>(data.data()), length)) break;
    in.ignore(4);  // CRC
    if (type == "IHDR") {
      if (length < 13) break;
      indexed = data[9] == 3;
      if (!indexed) return std::nullopt;
    } else if (type == "PLTE" && indexed) {
      std::vector<cv::Vec3b> palette;
      for (size_t i = 0; i + 2 < data.size(); i += 3) palette.emplace_back(data[i + 2], data[i + 1], data[i]);
      return palette;
    }
  }
  if (indexed) throw std::runtime_error(path + ": indexed PNG without a palette");
  return std::nullopt;
}

cv::Mat PaletteIndices(const cv::Mat& bgr, const std::vector<cv::Vec3b>& palette, const std::string& path) {
  std::map<uint32_t, unsigned char> index_of;
  const auto key = [](const cv::Vec3b& c) { return (uint32_t{c[0]} << 16) | (uint32_t{c[1]} << 8) | c[2]; };
  for (size_t i = palette.size(); i-- > 0;) index_of[key(palette[i])] = static_cast<unsigned char>(i);
  cv::Mat indices(bgr.size(), CV_8U);
  uint32_t last_key = ~0u;
  unsigned char last_index = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* in = bgr.ptr<cv::Vec3b>(y);
    auto* out = indices.ptr<unsigned char>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const uint32_t k = key(in[x]);
      if (k != last_key) {
        const auto it = index_of.find(k);
        if (it == index_of.end()) throw std::runtime_error(path + ": a colour that is not in the PNG's palette");
        last_key = k, last_index = it->second;
      }
      out[x] = last_index;
    }
  }
  return indices;
}

}  // namespace maskfarm
