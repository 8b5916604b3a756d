#pragma once
// A temporal mask: l frames x p classes of masking decisions (0 = keep, 1 = mask). The one mask
// type of maskfarm: sampled, run, aggregated, selected and stored as this.

#include <cstdint>
#include <string>
#include <vector>

namespace maskfarm {

struct TemporalMask {
  int frames = 0;
  int classes = 0;
  // Class-major: the decisions for class c are bits[c * frames, (c + 1) * frames), because every
  // class column is sampled, thresholded and selected on its own.
  std::vector<uint8_t> bits;

  TemporalMask() = default;
  TemporalMask(int frame_count, int class_count, uint8_t fill = 0);

  uint8_t At(int frame, int cls) const { return bits[Index(frame, cls)]; }
  void Set(int frame, int cls, uint8_t value) { bits[Index(frame, cls)] = value; }
  // The classes masked at `frame`: bit c set = class c is masked (at most 32 classes), which is
  // how a SLAM run asks for a frame's masks.
  uint32_t ClassBits(int frame) const {
    uint32_t bits_set = 0;
    for (int c = 0; c < classes; ++c) bits_set |= static_cast<uint32_t>(At(frame, c)) << c;
    return bits_set;
  }
  // ClassBits of every frame, in frame order: the order in which a SLAM run reads the mask.
  std::vector<uint32_t> FrameBits() const;
  const uint8_t* Column(int cls) const { return bits.data() + static_cast<size_t>(cls) * frames; }
  uint8_t* Column(int cls) { return bits.data() + static_cast<size_t>(cls) * frames; }

  bool operator==(const TemporalMask& other) const {
    return frames == other.frames && classes == other.classes && bits == other.bits;
  }

 private:
  size_t Index(int frame, int cls) const { return static_cast<size_t>(cls) * frames + frame; }
};

// The line format of `maskfarm sample`, read by other tools: a JSON array of p strings of '0'/'1',
// each of length l, one string per class.
std::string FormatMaskLine(const TemporalMask& mask);
// Throws std::invalid_argument with the reason (not JSON, ragged strings, other characters).
TemporalMask ParseMaskLine(const std::string& line);

// Sets class `cls` of `mask` from a column in text, one '0'/'1' per frame (how candidates are
// stored).
void SetColumnFromText(TemporalMask& mask, int cls, const std::string& column);

// True when every maximal run of 0s in column `cls` is >= k0 long and every run of 1s >= k1.
bool ColumnRespectsRuns(const TemporalMask& mask, int cls, int k0, int k1);

}  // namespace maskfarm
