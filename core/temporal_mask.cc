#include "core/temporal_mask.h"

#include <nlohmann/json.hpp>

#include <stdexcept>

namespace maskfarm {

TemporalMask::TemporalMask(int frame_count, int class_count, uint8_t fill)
    : frames(frame_count),
      classes(class_count),
      bits(static_cast<size_t>(frame_count) * class_count, fill) {}

std::string FormatMaskLine(const TemporalMask& mask) {
  std::string line = "[";
  line.reserve(static_cast<size_t>(mask.classes) * (mask.frames + 3) + 2);
  for (int c = 0; c < mask.classes; ++c) {
    if (c > 0) line += ',';
    line += '"';
    const uint8_t* column = mask.Column(c);
    for (int f = 0; f < mask.frames; ++f) line += column[f] ? '1' : '0';
    line += '"';
  }
  line += ']';
  return line;
}

void SetColumnFromText(TemporalMask& mask, int cls, const std::string& column) {
  for (int f = 0; f < mask.frames; ++f) mask.Set(f, cls, column[static_cast<size_t>(f)] == '1');
}

TemporalMask ParseMaskLine(const std::string& line) {
  nlohmann::json parsed;
  try {
    parsed = nlohmann::json::parse(line);
  } catch (const nlohmann::json::parse_error&) {
    throw std::invalid_argument("temporal mask is not JSON (expected an array of '0'/'1' strings)");
  }
  if (!parsed.is_array() || parsed.empty()) {
    throw std::invalid_argument("temporal mask must be a non-empty JSON array of strings");
  }
  const int classes = static_cast<int>(parsed.size());
  int frames = -1;
  TemporalMask mask;
  for (int c = 0; c < classes; ++c) {
    if (!parsed[c].is_string()) {
      throw std::invalid_argument("temporal mask class " + std::to_string(c) + " is not a string");
    }
    const std::string& column = parsed[c].get_ref<const std::string&>();
    if (frames < 0) {
      frames = static_cast<int>(column.size());
      if (frames == 0) throw std::invalid_argument("temporal mask has zero frames");
      mask = TemporalMask(frames, classes);
    } else if (static_cast<int>(column.size()) != frames) {
      throw std::invalid_argument("temporal mask class " + std::to_string(c) + " has " +
                                  std::to_string(column.size()) + " frames, class 0 has " +
                                  std::to_string(frames));
    }
    for (int f = 0; f < frames; ++f) {
      const char ch = column[static_cast<size_t>(f)];
      if (ch != '0' && ch != '1') {
        throw std::invalid_argument("temporal mask class " + std::to_string(c) + " frame " +
                                    std::to_string(f) + " is '" + std::string(1, ch) +
                                    "', expected '0' or '1'");
      }
      mask.Set(f, c, ch == '1');
    }
  }
  return mask;
}

bool ColumnRespectsRuns(const TemporalMask& mask, int cls, int k0, int k1) {
  const uint8_t* column = mask.Column(cls);
  int run = 0;
  for (int f = 0; f < mask.frames; ++f) {
    ++run;
    const bool run_ends = f + 1 == mask.frames || column[f + 1] != column[f];
    if (run_ends) {
      if (run < (column[f] ? k1 : k0)) return false;
      run = 0;
    }
  }
  return true;
}

std::vector<uint32_t> TemporalMask::FrameBits() const {
  std::vector<uint32_t> per_frame(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) per_frame[static_cast<size_t>(f)] = ClassBits(f);
  return per_frame;
}

}  // namespace maskfarm
