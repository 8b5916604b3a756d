#include "results/label_export.h"

#include "core/atomic_file.h"
#include "core/enum_names.h"
#include "core/temporal_mask.h"
#include "results/results.h"
#include "sampler/random.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

constexpr EnumName<LabelFormat> kFormatNames[] = {
    {LabelFormat::kJson, "json"}, {LabelFormat::kCsv, "csv"}, {LabelFormat::kNpy, "npy"}};

nlohmann::json Figures(const ItemSummary& s) {
  auto value = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {{"usm", value(s.usm)},
          {"ate_rmse", value(s.ate_rmse)},
          {"tracking_rate", value(s.tracking_rate)},
          {"runs", s.runs},
          {"failures", s.failures}};
}

// Held-out figures, with the in-sample ones (on the seeds that chose the label) beside them.
nlohmann::json Scores(const MaskSummaries& m) {
  nlohmann::json j = Figures(m.held_out);
  j["in_sample"] = Figures(m.in_sample);
  return j;
}

// Frames x classes, 0/1.
nlohmann::json LabelRows(const TemporalMask& label) {
  nlohmann::json rows = nlohmann::json::array();
  for (int f = 0; f < label.frames; ++f) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < label.classes; ++c) row.push_back(static_cast<int>(label.At(f, c)));
    rows.push_back(row);
  }
  return rows;
}

// NumPy .npy, format 1.0: magic, header dict padded to a multiple of 64 bytes, raw uint8 data
// (frames x classes, row-major).
std::string Npy(const TemporalMask& label) {
  std::string header = "{'descr': '|u1', 'fortran_order': False, 'shape': (" +
                       std::to_string(label.frames) + ", " + std::to_string(label.classes) + "), }";
  const size_t total = 10 + header.size() + 1;
  header += std::string((64 - total % 64) % 64, ' ') + "\n";
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  const auto length = static_cast<uint16_t>(header.size());
  out += static_cast<char>(length & 0xff);
  out += static_cast<char>(length >> 8);
  out += header;
  for (int f = 0; f < label.frames; ++f)
    for (int c = 0; c < label.classes; ++c) out += static_cast<char>(label.At(f, c));
  return out;
}

// One CSV field as RFC 4180 writes it: quoted, with its quotes doubled, when it holds a comma, a
// quote or a line break (a path may hold any of them).
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// The frame's line in its list (rgb.txt, ...); empty for records made before they were kept.
std::string ListLine(const SequenceRecord& s, int frame) {
  return s.list_lines.empty() ? std::string() : std::to_string(s.list_lines[static_cast<size_t>(frame)]);
}

std::string Csv(const SequenceResults& r, const TemporalMask& label) {
  const SequenceRecord& s = r.sequence;
  std::string csv = "frame,list_line,stamp,image";
  for (const auto& c : s.classes) csv += "," + CsvField(c);
  csv += "\n";
  for (int f = 0; f < s.frames; ++f) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f", s.stamps[static_cast<size_t>(f)]);
    csv += std::to_string(f) + "," + ListLine(s, f) + "," + stamp + "," + CsvField(r.images[static_cast<size_t>(f)]);
    for (int c = 0; c < label.classes; ++c) csv += "," + std::to_string(label.At(f, c));
    csv += "\n";
  }
  return csv;
}

std::string ScoresCsv(const nlohmann::json& scores) {
  std::string table = "what,usm,ate_rmse,tracking_rate\n";
  for (const char* what : {"label", "no_mask", "full_mask"}) {
    table += std::string(what);
    for (const char* key : {"usm", "ate_rmse", "tracking_rate"}) {
      const auto& value = scores[what][key];
      table += "," + (value.is_null() ? std::string() : std::to_string(value.get<double>()));
    }
    table += "\n";
  }
  return table;
}

// The paper's training samples: for each frame k >= 49, 49 distinct earlier frames (seeded,
// sorted) followed by k.
nlohmann::json TrainingIndex(int frames, uint64_t seed, const std::string& sequence) {
  nlohmann::json samples = nlohmann::json::array();
  for (int k = 49; k < frames; ++k) {
    Rng rng(StreamKey(seed, sequence, static_cast<uint64_t>(k), 0x7ea));
    std::vector<int> pool(static_cast<size_t>(k));
    for (int i = 0; i < k; ++i) pool[static_cast<size_t>(i)] = i;
    for (int i = 0; i < 49; ++i) {  // partial Fisher-Yates with our own range mapping
      const auto j = static_cast<size_t>(i) + rng.UniformBelow(static_cast<uint64_t>(k - i));
      std::swap(pool[static_cast<size_t>(i)], pool[j]);
    }
    std::vector<int> chosen(pool.begin(), pool.begin() + 49);
    std::sort(chosen.begin(), chosen.end());
    chosen.push_back(k);
    samples.push_back(chosen);
  }
  return samples;
}

// An export points a training run at the images: paths that do not exist (the data moved, or
// another dataset was annotated into the database) make it fail, naming the first one.
void CheckImagesExist(const SequenceResults& r) {
  for (const std::string& image : r.images) {
    if (!fs::exists(image)) {
      throw std::runtime_error(image + ": no such image (sequence " + r.sequence.name +
                               "; if the dataset moved, give --dataset-root)");
    }
  }
}

void ExportSequence(const SequenceResults& r, const ExportOptions& options) {
  const SequenceRecord& s = r.sequence;
  const fs::path out(options.out);
  const TemporalMask label = ParseMaskLine(r.label->mask);
  nlohmann::json scores = {{"label", Scores(r.labelled)},
                           {"no_mask", Scores(r.no_mask)},
                           {"full_mask", Scores(r.full_mask)}};
  if (r.oracle.held_out.runs > 0) scores["oracle"] = Scores(r.oracle);
  const nlohmann::json meta = {{"sequence", s.name},
                               {"classes", s.classes},
                               {"stamps", s.stamps},
                               {"root", r.root},
                               {"images", r.images},
                               {"list_lines", s.list_lines},
                               {"scores", scores}};
  auto write = [&](const std::string& suffix, const std::string& bytes) {
    const fs::path file = out / (s.name + suffix);  // a name "2023/seq01" writes into 2023/
    fs::create_directories(file.parent_path());
    WriteFileAtomically(file.string(), bytes);
  };
  if (options.format == LabelFormat::kJson) {
    nlohmann::json j = meta;
    j["labels"] = LabelRows(label);
    write(".json", j.dump(1) + "\n");
  } else if (options.format == LabelFormat::kCsv) {
    write(".csv", Csv(r, label));
    write(".scores.csv", ScoresCsv(scores));
  } else {
    write(".npy", Npy(label));
    write(".meta.json", meta.dump(1) + "\n");
  }
  if (options.training_index) {
    const nlohmann::json index = {{"sequence", s.name},
                                  {"samples", TrainingIndex(s.frames, options.seed, s.name)}};
    write(".index.json", index.dump() + "\n");
  }
}

}  // namespace

LabelFormat ParseLabelFormat(const std::string& name) {
  return ParseName(kFormatNames, name, "format");
}

int ExportLabels(const Database& db, const ExportOptions& options) {
  std::vector<SequenceResults> labelled;
  for (const SequenceRecord& s : db.Sequences()) {
    SequenceResults r = LoadResults(db, s, options.dataset_root);
    if (!r.label || s.stage != SequenceStage::kLabelled) {
      std::cerr << "export: " << s.name << " is not labelled yet (stage "
                << SequenceStageName(s.stage) << "), skipped\n";
      continue;
    }
    CheckImagesExist(r);  // all before any file is written
    labelled.push_back(std::move(r));
  }
  fs::create_directories(options.out);
  for (const SequenceResults& r : labelled) ExportSequence(r, options);
  return static_cast<int>(labelled.size());
}

}  // namespace maskfarm
