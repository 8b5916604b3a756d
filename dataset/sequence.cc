#include "dataset/sequence.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace maskfarm {

namespace {

constexpr EnumName<SequenceLayout> kLayoutNames[] = {{SequenceLayout::kTum, "tum"},
                                                     {SequenceLayout::kKitti, "kitti"},
                                                     {SequenceLayout::kEuroc, "euroc"},
                                                     {SequenceLayout::kSynthetic, "synthetic"}};

}  // namespace

std::string LayoutName(SequenceLayout layout) { return NameOf(kLayoutNames, layout); }

DatasetKind DatasetKindOf(const Sequence& sequence) {
  return sequence.layout == SequenceLayout::kKitti ? DatasetKind::kKitti : DatasetKind::kIndoor;
}

std::vector<double> Sequence::Stamps() const {
  std::vector<double> stamps;
  for (const auto& f : frames) stamps.push_back(f.stamp);
  return stamps;
}

bool Sequence::Supports(SensorMode mode) const {
  if (frames.empty()) return false;
  switch (mode) {
    case SensorMode::kMono: return true;
    case SensorMode::kRgbd: return !frames.front().depth.empty();
    case SensorMode::kStereo: return !frames.front().right.empty() && calibration.baseline > 0;
  }
  return false;
}

TemporalMask ReadOracle(const Sequence& sequence) {
  if (sequence.oracle.empty()) throw std::runtime_error(sequence.root + ": no oracle.txt");
  return ReadOracleFile(sequence.oracle, sequence.classes, sequence.Frames());
}

TemporalMask ReadOracleFile(const std::string& path, const std::vector<std::string>& classes,
                            int frames) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::vector<std::string> columns;
  std::vector<std::vector<uint8_t>> rows;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream tokens(line);
    if (line.rfind("# timestamp", 0) == 0) {
      std::string word;
      tokens >> word >> word;
      while (tokens >> word) columns.push_back(word);
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    double stamp;
    tokens >> stamp;
    std::vector<uint8_t> row;
    int value;
    while (tokens >> value) row.push_back(static_cast<uint8_t>(value != 0));
    if (row.size() != columns.size()) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": expected " +
                               std::to_string(columns.size()) + " class values");
    }
    rows.push_back(row);
  }
  if (static_cast<int>(rows.size()) != frames) {
    throw std::runtime_error(path + ": " + std::to_string(rows.size()) + " rows for " +
                             std::to_string(frames) + " frames");
  }
  TemporalMask oracle(frames, static_cast<int>(classes.size()));
  for (size_t c = 0; c < classes.size(); ++c) {
    for (size_t k = 0; k < columns.size(); ++k) {
      if (columns[k] != classes[c]) continue;
      for (size_t f = 0; f < rows.size(); ++f) {
        oracle.Set(static_cast<int>(f), static_cast<int>(c), rows[f][k]);
      }
    }
  }
  return oracle;
}

}  // namespace maskfarm
