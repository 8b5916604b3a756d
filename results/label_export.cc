#include "results/label_export.h"

#include "core/atomic_file.h"
#include "core/enum_names.h"
#include "core/temporal_mask.h"
#include "core/usage_error.h"
#include "results/results.h"
#include "results/training_frames.h"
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

// What the files say of themselves (docs/training.md): the meaning of a row, of 1 and of a
// sample, where a reader would otherwise have to guess, and how the format writes a class the
// sequence does not have.
nlohmann::json FormatNote(LabelFormat format) {
  const std::string absent = format == LabelFormat::kJson  ? "null"
                             : format == LabelFormat::kNpy ? "-1"
                                                           : "an empty field";
  return {{"name", "maskfarm labels"},
          {"version", 2},
          {"rows", "one per frame the sequence kept, in order; frames the list holds but the sequence "
                   "left out (no depth near them, say) are no rows. A row's list_line is its line in "
                   "the frame list (rgb.txt, times.txt, cam0/data.csv), from 1"},
          {"labels", "labels[row][c] for the classes in `classes` order: 1 = mask class c at that frame "
                     "(drop the features on its pixels: the SLAM does better without them), 0 = keep "
                     "them, " + absent + " = the sequence has no such class"},
          {"informative", "a class with informative false has a label that is not evidence (why_not: "
                          "absent, never present in the masks, or no evidence: masking it on some frames "
                          "and not others never changed a sampled score, nor, for a sequence of one class, "
                          "did masking it always); leave it out of the loss"},
          {"sample", "a training sample for row k >= 49: 49 earlier rows and row k (the paper's 50 "
                     "frames; <sequence>.index.json lists them when written); its target is labels[k]"}};
}

// The label in the export's class order: 0/1, or `absent` for a class the sequence lacks.
template <typename T>
std::vector<std::vector<T>> LabelMatrix(const TemporalMask& label, const TrainingFrames& t, T absent) {
  std::vector<std::vector<T>> rows(static_cast<size_t>(label.frames));
  for (int f = 0; f < label.frames; ++f) {
    for (const ExportedClass& c : t.classes) {
      rows[static_cast<size_t>(f)].push_back(c.column < 0 ? absent : static_cast<T>(label.At(f, c.column)));
    }
  }
  return rows;
}

nlohmann::json LabelRows(const TemporalMask& label, const TrainingFrames& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : LabelMatrix<int>(label, t, -1)) {
    nlohmann::json j = nlohmann::json::array();
    for (int v : row) j.push_back(v < 0 ? nlohmann::json(nullptr) : nlohmann::json(v));
    rows.push_back(j);
  }
  return rows;
}

// NumPy .npy, format 1.0: magic, header dict padded to a multiple of 64 bytes, raw int8 data
// (frames x classes, row-major; -1: the sequence has no such class).
std::string Npy(const TemporalMask& label, const TrainingFrames& t) {
  std::string header = "{'descr': '|i1', 'fortran_order': False, 'shape': (" +
                       std::to_string(label.frames) + ", " + std::to_string(t.classes.size()) + "), }";
  const size_t total = 10 + header.size() + 1;
  header += std::string((64 - total % 64) % 64, ' ') + "\n";
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  const auto length = static_cast<uint16_t>(header.size());
  out += static_cast<char>(length & 0xff);
  out += static_cast<char>(length >> 8);
  out += header;
  for (const auto& row : LabelMatrix<int8_t>(label, t, -1))
    for (int8_t v : row) out += static_cast<char>(v);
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

// A row per frame: its files, then per class the label (1 = mask, empty: the sequence has no such
// class), whether the class is in the frame, and its mask file.
std::string Csv(const SequenceResults& r, const TemporalMask& label, const TrainingFrames& t) {
  std::string csv = "row,list_line,stamp,rgb,depth";
  for (const ExportedClass& c : t.classes) {
    csv += "," + CsvField("label." + c.name) + "," + CsvField("present." + c.name) + "," + CsvField("mask_file." + c.name);
  }
  csv += "\n";
  const auto labels = LabelMatrix<int>(label, t, -1);
  for (int f = 0; f < r.sequence.frames; ++f) {
    const ExportedFrame& frame = t.frames[static_cast<size_t>(f)];
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f", frame.stamp);
    csv += std::to_string(f) + "," + std::to_string(frame.list_line) + "," + stamp + "," + CsvField(frame.rgb) + "," +
           CsvField(frame.depth);
    for (size_t c = 0; c < t.classes.size(); ++c) {
      const int v = labels[static_cast<size_t>(f)][c];
      csv += "," + (v < 0 ? std::string() : std::to_string(v)) + "," + std::to_string(static_cast<int>(frame.present[c])) +
             "," + CsvField(frame.masks[c]);
    }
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

// The paper's training samples: for each row k >= 49, 49 distinct earlier rows (seeded, sorted)
// followed by k.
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

// A labelled sequence with everything its files hold, read before any file is written.
struct ExportedSequence {
  SequenceResults results;
  TrainingFrames training;
};

std::vector<std::string> ExportFiles(const std::string& name, const ExportOptions& options) {
  std::vector<std::string> files;
  if (options.format == LabelFormat::kJson) files = {name + ".json"};
  if (options.format == LabelFormat::kCsv) files = {name + ".csv", name + ".meta.json", name + ".scores.csv"};
  if (options.format == LabelFormat::kNpy) files = {name + ".npy", name + ".meta.json"};
  if (options.training_index) files.push_back(name + ".index.json");
  return files;
}

void ExportSequence(const ExportedSequence& e, const ExportOptions& options) {
  const SequenceResults& r = e.results;
  const SequenceRecord& s = r.sequence;
  const fs::path out(options.out);
  const TemporalMask label = ParseMaskLine(r.label->mask);
  nlohmann::json scores = {{"label", Scores(r.labelled)},
                           {"no_mask", Scores(r.no_mask)},
                           {"full_mask", Scores(r.full_mask)}};
  if (r.oracle.held_out.runs > 0) scores["oracle"] = Scores(r.oracle);
  std::vector<std::string> names;
  for (const ExportedClass& c : e.training.classes) names.push_back(c.name);
  nlohmann::json meta = {{"format", FormatNote(options.format)},
                         {"sequence", s.name},
                         {"classes", names},
                         {"sequence_classes", s.classes},
                         {"class_info", ClassInfoJson(e.training)},
                         {"camera", CameraJson(e.training)},
                         {"stamps", s.stamps},
                         {"root", r.root},
                         {"images", r.images},
                         {"list_lines", s.list_lines},
                         {"frames", FrameRowsJson(e.training)},
                         {"scores", scores}};
  auto write = [&](const std::string& suffix, const std::string& bytes) {
    const fs::path file = out / (s.name + suffix);  // a name "2023/seq01" writes into 2023/
    fs::create_directories(file.parent_path());
    WriteFileAtomically(file.string(), bytes);
  };
  if (options.format == LabelFormat::kJson) {
    meta["labels"] = LabelRows(label, e.training);
    write(".json", meta.dump(1) + "\n");
  } else if (options.format == LabelFormat::kCsv) {
    write(".csv", Csv(r, label, e.training));
    write(".meta.json", meta.dump(1) + "\n");
    write(".scores.csv", ScoresCsv(scores));
  } else {
    write(".npy", Npy(label, e.training));
    write(".meta.json", meta.dump(1) + "\n");
  }
  if (options.training_index) {
    const nlohmann::json index = {{"sequence", s.name},
                                  {"rows", "export rows (frames the sequence kept), not list lines"},
                                  {"samples", TrainingIndex(s.frames, options.seed, s.name)}};
    write(".index.json", index.dump() + "\n");
  }
}

// The export's column order: as asked, else every exported sequence's classes in the order they
// first appear (sequences by name). A sequence's class left out of an asked order is said.
std::vector<std::string> ColumnOrder(const std::vector<SequenceResults>& labelled, const ExportOptions& options) {
  std::vector<std::string> order = options.classes;
  for (const SequenceResults& r : labelled) {
    for (const std::string& c : r.sequence.classes) {
      if (std::find(order.begin(), order.end(), c) != order.end()) continue;
      if (options.classes.empty()) {
        order.push_back(c);
      } else {
        std::cerr << "export: " << r.sequence.name << ": class " << c << " is not in --classes, left out\n";
      }
    }
  }
  return order;
}

// export.json: what the folder holds, for a training run pointed at it.
nlohmann::json ExportManifest(const std::vector<ExportedSequence>& exported, const std::vector<std::string>& classes,
                              const ExportOptions& options) {
  nlohmann::json sequences = nlohmann::json::array();
  for (const ExportedSequence& e : exported) {
    nlohmann::json informative = nlohmann::json::object();
    for (const ExportedClass& c : e.training.classes) informative[c.name] = c.informative;
    sequences.push_back({{"name", e.results.sequence.name},
                         {"rows", e.results.sequence.frames},
                         {"files", ExportFiles(e.results.sequence.name, options)},
                         {"informative", informative}});
  }
  return {{"format", FormatNote(options.format)},
          {"label_format", std::string(NameOf(kFormatNames, options.format))},
          {"classes", classes},
          {"sequences", sequences}};
}

}  // namespace

LabelFormat ParseLabelFormat(const std::string& name) {
  return ParseName(kFormatNames, name, "format");
}

void ExportOptions::Check() const {
  if (out.empty()) throw UsageError("export: --out is empty");
  if (!dataset_root.empty() && !fs::is_directory(dataset_root)) {
    throw UsageError(dataset_root + ": no such folder (--dataset-root)");
  }
  for (size_t i = 0; i < classes.size(); ++i) {
    if (classes[i].empty()) throw UsageError("--classes: an empty class name");
    if (std::find(classes.begin(), classes.begin() + static_cast<long>(i), classes[i]) != classes.begin() + static_cast<long>(i)) {
      throw UsageError("--classes: " + classes[i] + " is named twice");
    }
  }
}

int ExportLabels(const Database& db, const ExportOptions& options) {
  options.Check();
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
  if (labelled.empty()) throw std::runtime_error(db.Path() + ": no labelled sequence to export");
  const std::vector<std::string> classes = ColumnOrder(labelled, options);
  std::vector<ExportedSequence> exported;
  for (SequenceResults& r : labelled) {
    TrainingFrames training = LoadTrainingFrames(r, classes);
    exported.push_back({std::move(r), std::move(training)});
  }
  fs::create_directories(options.out);
  for (const ExportedSequence& e : exported) ExportSequence(e, options);
  WriteFileAtomically((fs::path(options.out) / "export.json").string(),
                      ExportManifest(exported, classes, options).dump(1) + "\n");
  return static_cast<int>(exported.size());
}

}  // namespace maskfarm
