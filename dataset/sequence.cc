#include "dataset/sequence.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace maskfarm {

std::string LayoutName(SequenceLayout layout) {
  switch (layout) {
    case SequenceLayout::kTum: return "tum";
    case SequenceLayout::kKitti: return "kitti";
    case SequenceLayout::kEuroc: return "euroc";
    case SequenceLayout::kSynthetic: return "synthetic";
  }
  return "?";
}

SensorMode ParseSensorMode(const std::string& name) {
  if (name == "rgbd") return SensorMode::kRgbd;
  if (name == "stereo") return SensorMode::kStereo;
  if (name == "mono") return SensorMode::kMono;
  throw std::invalid_argument("unknown mode '" + name + "' (rgbd, stereo or mono)");
}

std::string SensorModeName(SensorMode mode) {
  switch (mode) {
    case SensorMode::kRgbd: return "rgbd";
    case SensorMode::kStereo: return "stereo";
    case SensorMode::kMono: return "mono";
  }
  return "?";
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

std::vector<std::vector<uint8_t>> ReadOracle(const Sequence& sequence) {
  if (sequence.oracle.empty()) throw std::runtime_error(sequence.root + ": no oracle.txt");
  return ReadOracleFile(sequence.oracle, sequence.classes, sequence.Frames());
}

std::vector<std::vector<uint8_t>> ReadOracleFile(const std::string& path,
                                                 const std::vector<std::string>& classes, int frames) {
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
  std::vector<std::vector<uint8_t>> oracle(rows.size(), std::vector<uint8_t>(classes.size(), 0));
  for (size_t c = 0; c < classes.size(); ++c) {
    for (size_t k = 0; k < columns.size(); ++k) {
      if (columns[k] != classes[c]) continue;
      for (size_t f = 0; f < rows.size(); ++f) oracle[f][c] = rows[f][k];
    }
  }
  return oracle;
}

}  // namespace maskfarm
