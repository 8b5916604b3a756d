#include "annotator/command_line.h"
#include "annotator/results.h"
#include "sampler/random.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

nlohmann::json Scores(const ItemSummary& s) {
  auto value = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  return {{"usm", value(s.usm)}, {"ate_rmse", value(s.ate_rmse)}, {"tracking_rate", value(s.tracking_rate)},
          {"runs", s.runs}, {"failures", s.failures}};
}

void WriteFile(const fs::path& path, const std::string& bytes) {
  const fs::path partial = path.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary);
    out << bytes;
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": cannot write (disk full?)");
  }
  fs::rename(partial, path);
}

// NumPy .npy, format 1.0: magic, header dict padded to a multiple of 64 bytes, raw uint8 data.
std::string Npy(const std::vector<std::vector<int>>& m, size_t classes) {
  std::string header = "{'descr': '|u1', 'fortran_order': False, 'shape': (" + std::to_string(m.size()) +
                       ", " + std::to_string(classes) + "), }";
  const size_t total = 10 + header.size() + 1;
  header += std::string((64 - total % 64) % 64, ' ') + "\n";
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  const auto length = static_cast<uint16_t>(header.size());
  out += static_cast<char>(length & 0xff);
  out += static_cast<char>(length >> 8);
  out += header;
  for (const auto& row : m)
    for (int v : row) out += static_cast<char>(v);
  return out;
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

}  // namespace

int ExportCommand(const std::vector<std::string>& args) {
  po::options_description options("export options");
  options.add_options()
      ("db", po::value<std::string>()->required(), "annotation database")
      ("out", po::value<std::string>()->required(), "output folder")
      ("format", po::value<std::string>()->default_value("json"), "json, csv or npy")
      ("training-index", "also write <sequence>.index.json: 49 past frames + frame k, per k >= 49")
      ("seed", po::value<unsigned long long>()->default_value(0), "seed of the training index");
  return RunCommand("export", "--db FILE --out DIR --format json|csv|npy", options, args,
                    [](const po::variables_map& v) {
    const std::string format = v["format"].as<std::string>();
    if (format != "json" && format != "csv" && format != "npy") {
      throw std::invalid_argument("--format must be json, csv or npy, got '" + format + "'");
    }
    const Database db(v["db"].as<std::string>(), Database::Mode::kReadOnly);
    const fs::path out(v["out"].as<std::string>());
    fs::create_directories(out);
    int written = 0;
    for (const SequenceRecord& s : db.Sequences()) {
      const SequenceResults r = LoadResults(db, s);
      if (!r.label || s.stage != "labelled") {
        std::cerr << "export: " << s.name << " is not labelled yet (stage " << s.stage << "), skipped\n";
        continue;
      }
      const auto labels = LabelMatrix(*r.label, s.frames, static_cast<int>(s.classes.size()));
      const nlohmann::json scores = {{"label", Scores(r.labelled)}, {"no_mask", Scores(r.no_mask)},
                                     {"full_mask", Scores(r.full_mask)}};
      const nlohmann::json meta = {{"sequence", s.name}, {"classes", s.classes}, {"stamps", s.stamps},
                                   {"images", s.images}, {"scores", scores}};
      if (format == "json") {
        nlohmann::json j = meta;
        j["labels"] = labels;
        WriteFile(out / (s.name + ".json"), j.dump(1) + "\n");
      } else if (format == "csv") {
        std::string csv = "frame,stamp,image";
        for (const auto& c : s.classes) csv += "," + c;
        csv += "\n";
        for (int f = 0; f < s.frames; ++f) {
          char stamp[32];
          std::snprintf(stamp, sizeof stamp, "%.6f", s.stamps[static_cast<size_t>(f)]);
          csv += std::to_string(f) + "," + stamp + "," + s.images[static_cast<size_t>(f)];
          for (int x : labels[static_cast<size_t>(f)]) csv += "," + std::to_string(x);
          csv += "\n";
        }
        WriteFile(out / (s.name + ".csv"), csv);
        std::string table = "what,usm,ate_rmse,tracking_rate\n";
        for (const char* what : {"label", "no_mask", "full_mask"}) {
          table += std::string(what);
          for (const char* key : {"usm", "ate_rmse", "tracking_rate"}) {
            const auto& value = scores[what][key];
            table += "," + (value.is_null() ? std::string() : std::to_string(value.get<double>()));
          }
          table += "\n";
        }
        WriteFile(out / (s.name + ".scores.csv"), table);
      } else {
        WriteFile(out / (s.name + ".npy"), Npy(labels, s.classes.size()));
        WriteFile(out / (s.name + ".meta.json"), meta.dump(1) + "\n");
      }
      if (v.count("training-index")) {
        WriteFile(out / (s.name + ".index.json"),
                  nlohmann::json{{"sequence", s.name},
                                 {"samples", TrainingIndex(s.frames, v["seed"].as<unsigned long long>(), s.name)}}
                          .dump() + "\n");
      }
      ++written;
    }
    std::cerr << "export: " << written << " sequence(s) -> " << out.string() << "\n";
    return kExitOk;
  });
}

}  // namespace maskfarm
