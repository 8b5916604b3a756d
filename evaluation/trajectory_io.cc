#include "evaluation/trajectory_io.h"

#include "core/enum_names.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace maskfarm {

namespace {

constexpr EnumName<TrajectoryFormat> kFormatNames[] = {
    {TrajectoryFormat::kTum, "tum"},
    {TrajectoryFormat::kKitti, "kitti"},
    {TrajectoryFormat::kEuroc, "euroc"}};

}  // namespace

TrajectoryFormat ParseTrajectoryFormat(const std::string& name) {
  return ParseName(kFormatNames, name, "trajectory format");
}

std::string FormatName(TrajectoryFormat format) { return NameOf(kFormatNames, format); }

namespace {

struct Row {
  int line = 0;
  std::vector<double> values;
  std::vector<std::string> tokens;
};

[[noreturn]] void Fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

std::vector<std::string> Tokenize(const std::string& text) {
  std::vector<std::string> tokens;
  std::string current;
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      if (!current.empty()) tokens.push_back(std::move(current));
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) tokens.push_back(std::move(current));
  return tokens;
}

bool ParseNumber(const std::string& token, double& value) {
  errno = 0;
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0';
}

// Reads the data rows of a text table. `numeric_columns` leading tokens of each row must be finite
// numbers; at least `numeric_columns` tokens and at most `max_columns` (0: any) are allowed. Lines
// that start with '#' and blank lines are skipped; so are header lines whose first token is not a
// number (it has no digit), but only before the first data row.
std::vector<Row> ReadTable(const std::string& path, size_t numeric_columns, size_t max_columns,
                           const std::string& expected) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::vector<Row> rows;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    const size_t first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos || text[first] == '#') continue;
    Row row;
    row.line = line;
    row.tokens = Tokenize(text);
    if (rows.empty() && row.tokens[0].find_first_of("0123456789") == std::string::npos &&
        row.tokens[0] != "nan" && row.tokens[0] != "inf") {
      continue;  // a header line without '#', such as "timestamp filename"
    }
    if (row.tokens.size() < numeric_columns || (max_columns && row.tokens.size() > max_columns)) {
      Fail(path, line, "expected " + expected + ", found " + std::to_string(row.tokens.size()) +
                           " values");
    }
    for (size_t i = 0; i < numeric_columns; ++i) {
      double value = 0;
      if (!ParseNumber(row.tokens[i], value)) {
        Fail(path, line, "value " + std::to_string(i + 1) + " '" + row.tokens[i] +
                             "' is not a number (expected " + expected + ")");
      }
      if (!std::isfinite(value)) {
        Fail(path, line, "value " + std::to_string(i + 1) + " is " + row.tokens[i] +
                             ", not a finite number");
      }
      row.values.push_back(value);
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) {
    throw EmptyTrajectoryError(path + ": no data lines (expected " + expected + ")");
  }
  return rows;
}

void CheckIncreasing(const std::string& path, const std::vector<Row>& rows,
                     const std::vector<double>& stamps) {
  for (size_t i = 1; i < stamps.size(); ++i) {
    if (stamps[i] == stamps[i - 1]) {
      Fail(path, rows[i].line, "duplicate timestamp " + rows[i].tokens[0] + " (also on line " +
                                   std::to_string(rows[i - 1].line) + ")");
    }
    if (stamps[i] < stamps[i - 1]) {
      Fail(path, rows[i].line, "timestamp " + rows[i].tokens[0] +
                                   " is earlier than the one before it (line " +
                                   std::to_string(rows[i - 1].line) +
                                   "): stamps must be sorted");
    }
  }
}

// Checks that stamps never decrease, then resolves runs of equal stamps as `policy` says.
void ResolveDuplicates(const std::string& path, const std::vector<Row>& rows,
                       DuplicateStamps policy, Trajectory& trajectory) {
  const auto& stamps = trajectory.stamps;
  for (size_t i = 1; i < stamps.size(); ++i) {
    if (stamps[i] < stamps[i - 1]) {
      Fail(path, rows[i].line, "timestamp " + rows[i].tokens[0] +
                                   " is earlier than the one before it (line " +
                                   std::to_string(rows[i - 1].line) +
                                   "): stamps must be sorted");
    }
  }
  if (policy == DuplicateStamps::kError) {
    CheckIncreasing(path, rows, stamps);
    return;
  }
  if (policy == DuplicateStamps::kKeepAll) {
    for (size_t i = 1; i < stamps.size(); ++i) {
      if (stamps[i] != stamps[i - 1]) continue;
      trajectory.warnings.push_back(path + ":" + std::to_string(rows[i].line) + ": duplicate timestamp " +
                                    rows[i].tokens[0] + " (also on line " + std::to_string(rows[i - 1].line) +
                                    "), both poses kept (as evo does)");
    }
    return;
  }
  Trajectory kept;
  kept.has_stamps = trajectory.has_stamps;
  for (size_t i = 0; i < stamps.size(); ++i) {
    const bool same_as_next = i + 1 < stamps.size() && stamps[i + 1] == stamps[i];
    const bool same_as_prev = i > 0 && stamps[i - 1] == stamps[i];
    const bool drop = policy == DuplicateStamps::kKeepLast ? same_as_next : same_as_prev;
    if (drop) {
      kept.warnings.push_back(path + ":" + std::to_string(rows[i].line) + ": duplicate timestamp " +
                              rows[i].tokens[0] + ", pose ignored (the " +
                              (policy == DuplicateStamps::kKeepLast ? "later" : "earlier") +
                              " one is kept)");
      continue;
    }
    kept.Add(stamps[i], trajectory.positions[i], trajectory.orientations[i]);
  }
  trajectory = std::move(kept);
}

Eigen::Quaterniond CheckedQuaternion(const std::string& path, int line, double w, double x,
                                     double y, double z) {
  Eigen::Quaterniond q(w, x, y, z);
  if (q.norm() < 1e-6) Fail(path, line, "orientation quaternion has norm 0");
  return q.normalized();
}

}  // namespace

Trajectory ReadTumTrajectory(const std::string& path, DuplicateStamps duplicates) {
  const std::string expected = "8 values: timestamp tx ty tz qx qy qz qw";
  const std::vector<Row> rows = ReadTable(path, 8, 8, expected);
  Trajectory trajectory;
  for (const Row& r : rows) {
    const auto& v = r.values;
    trajectory.Add(v[0], Eigen::Vector3d(v[1], v[2], v[3]),
                   CheckedQuaternion(path, r.line, v[7], v[4], v[5], v[6]));
  }
  ResolveDuplicates(path, rows, duplicates, trajectory);
  return trajectory;
}

// The first column of a table as increasing stamps.
static std::vector<double> ReadStampColumn(const std::string& path, size_t max_columns,
                                           const std::string& expected) {
  const std::vector<Row> rows = ReadTable(path, 1, max_columns, expected);
  std::vector<double> stamps;
  for (const Row& r : rows) stamps.push_back(r.values[0]);
  CheckIncreasing(path, rows, stamps);
  return stamps;
}

std::vector<double> ReadTimesFile(const std::string& path) {
  return ReadStampColumn(path, 1, "1 value: timestamp");
}

Trajectory ReadKittiTrajectory(const std::string& path, const std::string& times_path) {
  const std::vector<Row> rows =
      ReadTable(path, 12, 12, "12 values: a 3x4 row-major pose [R | t]");
  std::vector<double> stamps;
  if (!times_path.empty()) {
    stamps = ReadTimesFile(times_path);
    if (stamps.size() != rows.size()) {
      throw std::runtime_error(times_path + ": " + std::to_string(stamps.size()) +
                               " stamps for the " + std::to_string(rows.size()) + " poses of " +
                               path);
    }
  }
  Trajectory trajectory;
  trajectory.has_stamps = !times_path.empty();
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& v = rows[i].values;
    Eigen::Matrix3d rotation;
    rotation << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    const Eigen::Quaterniond q(rotation);
    trajectory.Add(stamps.empty() ? static_cast<double>(i) : stamps[i],
                   Eigen::Vector3d(v[3], v[7], v[11]),
                   CheckedQuaternion(path, rows[i].line, q.w(), q.x(), q.y(), q.z()));
  }
  return trajectory;
}

Trajectory ReadEurocTrajectory(const std::string& path, DuplicateStamps duplicates) {
  const std::string expected = "at least 8 values: timestamp [ns], p x y z, q w x y z";
  const std::vector<Row> rows = ReadTable(path, 8, 0, expected);
  Trajectory trajectory;
  for (const Row& r : rows) {
    const auto& v = r.values;
    // As evo does: the nanosecond stamp read as a double, then divided.
    trajectory.Add(v[0] / 1e9, Eigen::Vector3d(v[1], v[2], v[3]),
                   CheckedQuaternion(path, r.line, v[4], v[5], v[6], v[7]));
  }
  ResolveDuplicates(path, rows, duplicates, trajectory);
  return trajectory;
}

Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format,
                          const std::string& times_path, DuplicateStamps duplicates) {
  switch (format) {
    case TrajectoryFormat::kTum: return ReadTumTrajectory(path, duplicates);
    case TrajectoryFormat::kKitti: return ReadKittiTrajectory(path, times_path);
    case TrajectoryFormat::kEuroc: return ReadEurocTrajectory(path, duplicates);
  }
  throw std::invalid_argument("unknown trajectory format");
}

void WriteTumTrajectory(const std::string& path, const Trajectory& trajectory) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) throw std::runtime_error(path + ": cannot write file");
  std::fprintf(out, "# timestamp tx ty tz qx qy qz qw\n");
  for (size_t i = 0; i < trajectory.Size(); ++i) {
    const auto& p = trajectory.positions[i];
    const auto& q = trajectory.orientations[i];
    std::fprintf(out, "%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", trajectory.stamps[i], p.x(),
                 p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
  }
  const bool ok = std::fflush(out) == 0 && !std::ferror(out);
  if (std::fclose(out) != 0 || !ok) throw std::runtime_error(path + ": write failed (disk full?)");
}

std::vector<double> ReadFrameStamps(const std::string& path) {
  return ReadStampColumn(path, 0, "a timestamp, then optionally a file name");
}

}  // namespace maskfarm
