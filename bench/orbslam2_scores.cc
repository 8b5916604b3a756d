// Scores of temporal masks by an external SLAM run through maskfarm's own command (or server) backend, in
// the format of ../shared/refdata/orbslam2_scores/scores.jsonl (one line per sequence and mask,
// three runs each): for every (sequence, mask) of a reference file, the sequence is rendered as
// its name says (`<scenario>-<seed>`, as many frames as the mask: `maskfarm synth`), and the
// config's command or server backend runs the mask `--runs` times (seeds S..S+N-1, S from
// `--seed`, 1 by default), each run scored as the farm scores runs. Used with the ORB-SLAM2 kit
// (bench/orbslam2_kit.sh) to make ORB-SLAM2 reference scores and to compare two ways of masking
// (docs/orbslam2.md); `proxy_fidelity --against` compares two such files.
//
//   orbslam2_scores --config FARM.json --masks-from REF.jsonl --out OUT.jsonl
//                   [--runs 3] [--seed 1] [--jobs 2] [--work DIR] [--sequences a,b] [--mode rgbd|mono|stereo]
//                   [--trajectories DIR]
// --seed S: a second file made with other seeds (4 after a file of seeds 1-3) holds ORB-SLAM2's runs
// of the same masks independent of the first's; proxy_fidelity --against ranks one file against the
// other, which is what a stand-in that ranked exactly as ORB-SLAM2 does would score.
// --mode: the sensor the sequences are rendered for and the runs scored as (mono: Sim(3)).
#include "annotator/farm_config.h"
#include "annotator/run_scoring.h"
#include "bench/run_frames.h"
#include "core/sensor_mode.h"
#include "core/temporal_mask.h"
#include "dataset/sequence_reader.h"
#include "slam_runner/command_backend.h"
#include "slam_runner/server_backend.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace maskfarm;

namespace {

struct Item {
  std::string sequence, mask_name, mask;
  nlohmann::json runs = nlohmann::json::array();
};

struct Arguments {
  std::string config, masks_from, out, work = (fs::temp_directory_path() / "maskfarm_orbslam2_scores").string();
  std::string trajectories;  // --trajectories DIR: each run's poses, DIR/<sequence>/<mask>-<seed>.txt
  int runs = 3, first_seed = 1, jobs = 2;
  std::set<std::string> sequences;
  SensorMode mode = SensorMode::kRgbd;
};

Arguments Parse(std::vector<std::string> args) {
  Arguments a;
  for (size_t i = 0; i + 1 < args.size(); i += 2) {
    const std::string& flag = args[i];
    const std::string& value = args[i + 1];
    if (flag == "--config") a.config = value;
    else if (flag == "--masks-from") a.masks_from = value;
    else if (flag == "--out") a.out = value;
    else if (flag == "--work") a.work = value;
    else if (flag == "--trajectories") a.trajectories = value;
    else if (flag == "--runs") a.runs = std::stoi(value);
    else if (flag == "--seed") a.first_seed = std::stoi(value);
    else if (flag == "--jobs") a.jobs = std::stoi(value);
    else if (flag == "--mode") a.mode = ParseSensorMode(value);
    else if (flag == "--sequences") {
      std::stringstream in(value);
      for (std::string s; std::getline(in, s, ',');) a.sequences.insert(s);
    } else {
      throw std::invalid_argument(flag + ": unknown flag");
    }
  }
  if (args.size() % 2 != 0 || a.config.empty() || a.masks_from.empty() || a.out.empty() || a.runs < 1 ||
      a.first_seed < 1 || a.jobs < 1) {
    throw std::invalid_argument("usage: orbslam2_scores --config FARM.json --masks-from REF.jsonl --out OUT.jsonl "
                                "[--runs N] [--seed S] [--jobs N] [--work DIR] [--sequences a,b] [--mode rgbd|mono|stereo] "
                                "[--trajectories DIR]");
  }
  return a;
}

std::vector<Item> ReadItems(const Arguments& a) {
  std::ifstream in(a.masks_from);
  if (!in) throw std::runtime_error(a.masks_from + ": cannot read");
  std::vector<Item> items;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line);
    Item item{j.at("sequence"), j.at("mask_name"), j.at("mask")};
    if (a.sequences.empty() || a.sequences.count(item.sequence)) items.push_back(item);
  }
  return items;
}

// The sequence `<scenario>-<seed>` with `frames` frames, rendered once into the work folder.
std::string Render(const std::string& name, size_t frames, const Arguments& a) {
  const std::string suffix = a.mode == SensorMode::kRgbd ? "" : "-" + SensorModeName(a.mode);
  const fs::path path = fs::path(a.work) / "sequences" / (name + "-" + std::to_string(frames) + suffix);
  if (fs::exists(path / "synth.json")) return path.string();
  const std::string scenario = name.substr(0, name.rfind('-')), seed = name.substr(name.rfind('-') + 1);
  const std::string synth = std::string(MASKFARM_BINARY) + " synth --scenario " + scenario + " --seed " + seed +
                            " --mode " + SensorModeName(a.mode) + " --frames " + std::to_string(frames) + " --force --out '" + path.string() + "' 2>/dev/null";
  if (std::system(synth.c_str()) != 0) throw std::runtime_error(name + ": cannot render it (" + synth + ")");
  return path.string();
}

// The last non-empty line of a run's log tail: what a failed run said last.
std::string LastLine(std::string text) {
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text.substr(text.rfind('\n') + 1);  // npos + 1 is 0: a single line whole
}

CommandBackendOptions BackendOptions(const FarmConfig& config, const std::string& work, SensorMode mode) {
  CommandBackendOptions options;
  options.mode = mode;  // the view's lists: RGB-D's association file, or rgb.txt (+ right.txt)
  options.command = config.command.command;
  options.trajectory_format = config.command.trajectory_format;
  options.timeout_seconds = config.run_timeout;
  options.work_dir = work + "/runs";
  options.view.cache_dir = work + "/masked-m" + std::to_string(config.command.mask_margin);
  options.view.mask_margin = config.command.mask_margin;
  options.view.mask_files = config.command.MaskFiles();
  options.view.time_scale = config.command.time_scale;
  fs::create_directories(options.work_dir);
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Arguments a = Parse(std::vector<std::string>(argv + 1, argv + argc));
    const FarmConfig config = FarmConfig::FromFile(a.config);
    if (config.backend != "command" && config.backend != "server") {
      throw std::invalid_argument(a.config + ": needs a command or server backend");
    }
    std::vector<Item> items = ReadItems(a);
    // Resumable: each finished mask is appended to OUT.partial at once; a run that is stopped
    // and started again does only the masks that file lacks. OUT is written whole at the end.
    const std::string partial_path = a.out + ".partial";
    std::map<std::pair<std::string, std::string>, nlohmann::json> finished_before;
    {
      std::ifstream in(partial_path);
      for (std::string line; std::getline(in, line);) {
        if (line.empty()) continue;
        const auto j = nlohmann::json::parse(line, nullptr, false);
        if (!j.is_discarded() && j.contains("runs")) finished_before[{j.at("sequence"), j.at("mask_name")}] = j.at("runs");
      }
    }
    std::vector<size_t> todo;
    for (size_t i = 0; i < items.size(); ++i) {
      const auto it = finished_before.find({items[i].sequence, items[i].mask_name});
      if (it != finished_before.end()) {
        items[i].runs = it->second;
      } else {
        todo.push_back(i);
      }
    }
    std::ofstream partial(partial_path, std::ios::app);
    std::map<std::string, Sequence> sequences;
    std::map<std::string, Trajectory> groundtruth;
    for (const Item& item : items) {
      if (sequences.count(item.sequence)) continue;
      sequences[item.sequence] = ReadSequence(Render(item.sequence, item.mask.size(), a));
      groundtruth[item.sequence] = ReadGroundTruth(sequences[item.sequence]);
    }
    std::atomic<size_t> next{0}, done{0};
    std::mutex print;
    std::string first_failure;  // the last line of the first run that did not end ok, under `print`
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> workers;
    for (int w = 0; w < a.jobs; ++w) {
      workers.emplace_back([&, w] {
        // A backend per sequence: its cache of masked images is keyed by frame names, which
        // sequences share.
        std::map<std::string, std::unique_ptr<SlamBackend>> backends;
        for (size_t t; (t = next++) < todo.size();) {
          Item& item = items[todo[t]];
          const Sequence& sequence = sequences.at(item.sequence);
          auto& backend = backends[item.sequence];
          if (!backend) {
            const CommandBackendOptions options =
                BackendOptions(config, a.work + "/worker-" + std::to_string(w) + "/" + item.sequence, a.mode);
            if (config.backend == "server") {
              backend = std::make_unique<ServerBackend>(options);
            } else {
              backend = std::make_unique<CommandBackend>(options);
            }
          }
          TemporalMask mask(sequence.Frames(), 1);
          SetColumnFromText(mask, 0, item.mask);
          const ScoringOptions scoring = ScoringOptions::For(sequence, a.mode, config.lambda);
          for (int seed = a.first_seed; seed < a.first_seed + a.runs; ++seed) {
            const RunResult run = backend->Run(sequence, mask, static_cast<uint64_t>(seed));
            const RunScore score = ScoreRun(sequence, groundtruth.at(item.sequence), run, scoring);
            if (!a.trajectories.empty()) WriteRunFrames(a.trajectories, item.sequence, item.mask_name, seed, run);
            if (run.status != RunStatus::kOk) {
              std::lock_guard<std::mutex> lock(print);
              if (first_failure.empty()) first_failure = LastLine(run.log_tail);
            }
            item.runs.push_back({{"seed", seed},
                                 {"usm", score.Value()},
                                 {"tracking_rate", score.tracking_rate},
                                 {"ate_rmse", score.ate_rmse ? nlohmann::json(*score.ate_rmse) : nlohmann::json()},
                                 {"status", RunStatusName(run.status)},
                                 {"seconds", run.seconds}});
          }
          const size_t finished = ++done;
          const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          std::lock_guard<std::mutex> lock(print);
          partial << nlohmann::json{{"sequence", item.sequence}, {"mask_name", item.mask_name}, {"mask", item.mask},
                                    {"runs", item.runs}}.dump()
                  << std::endl;
          std::fprintf(stderr, "orbslam2_scores: %zu/%zu masks, %.2f masks/s, ETA %.0f s\n", finished, todo.size(),
                       finished / seconds, (todo.size() - finished) * seconds / finished);
        }
      });
    }
    for (auto& t : workers) t.join();
    std::ofstream out(a.out);
    for (const Item& item : items) {
      out << nlohmann::json{{"sequence", item.sequence}, {"mask_name", item.mask_name}, {"mask", item.mask},
                            {"runs", item.runs}}
                 .dump()
          << "\n";
    }
    if (!out) throw std::runtime_error(a.out + ": cannot write");
    partial.close();
    fs::remove(partial_path);
    std::fprintf(stderr, "orbslam2_scores: %zu masks x %d runs in %s\n", items.size(), a.runs, a.out.c_str());
    // More runs not ok than the config's max_failure_rate allows: the SLAM did not run as
    // configured (proxy_fidelity leaves such sequences out).
    size_t runs = 0, not_ok = 0;
    for (const Item& item : items) {
      for (const auto& run : item.runs) ++runs, not_ok += run.value("status", "ok") != "ok";
    }
    if (config.TooManyNotOk(not_ok, runs)) {
      std::fprintf(stderr, "orbslam2_scores: %s: %zu of %zu runs not ok (the first: %s)\n", a.out.c_str(), not_ok,
                   runs, first_failure.empty() ? "no message" : first_failure.c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "orbslam2_scores: %s\n", e.what());
    return 1;
  }
}
