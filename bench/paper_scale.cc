// An annotation at the paper's scale: `maskfarm annotate` with the default config (200 masks x 10
// runs, the refinement within as many runs again, the held-out evaluation) on one synthetic
// sequence of 1,000 frames, on the machine's workers. Prints, per stage, the runs, the frames they
// cover, the wall time and frames/s/core (frames / (wall x jobs)), then the whole job's. Target
// (issue 24): under 10 minutes on 2 cores. With --unshared the same job again with orbvo's shared
// prefixes off (`"share_prefixes": false`), and the two labels compared: sharing changes the cost
// of a run, never its result, so the labels must be the same.
//   paper_scale [--work DIR] [--scenario late-mover-near] [--frames 1000] [--jobs 2] [--unshared]
#include "db/database.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Options {
  fs::path work = fs::temp_directory_path() / "maskfarm_paper_scale";
  std::string scenario = "late-mover-near";
  int frames = 1000;
  int jobs = 2;
  bool unshared = false;
};

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "paper_scale: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--work") o.work = value();
    else if (arg == "--scenario") o.scenario = value();
    else if (arg == "--frames") o.frames = std::stoi(value());
    else if (arg == "--jobs") o.jobs = std::stoi(value());
    else if (arg == "--unshared") o.unshared = true;
    else {
      std::fprintf(stderr, "usage: paper_scale [--work DIR] [--scenario S] [--frames N] [--jobs N] [--unshared]\n");
      std::exit(2);
    }
  }
  return o;
}

void Run(const std::string& command) {
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "paper_scale: failed: %s\n", command.c_str());
    std::exit(1);
  }
}

struct StageTime {
  long runs = 0;
  double seconds = 0;
};

// The progress lines' final form, "STAGE SEQUENCE: N/N (100%), R/s, took S s", summed by stage
// (the refinement reports each round).
std::map<std::string, StageTime> StageTimes(const fs::path& log) {
  std::map<std::string, StageTime> stages;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) {
    const size_t took = line.find(", took ");
    const size_t colon = line.find(": ");
    if (took == std::string::npos || colon == std::string::npos || line.rfind("features", 0) == 0) continue;
    StageTime& t = stages[line.substr(0, line.find(' '))];
    t.runs += std::atol(line.c_str() + colon + 2);
    t.seconds += std::atof(line.c_str() + took + 7);
  }
  return stages;
}

struct Job {
  double wall = 0;
  std::string label;
};

Job Annotate(const Options& o, const std::string& maskfarm, const std::string& name, bool share) {
  const fs::path db = o.work / (name + ".sqlite"), log = o.work / (name + ".log");
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(db.string() + suffix);
  const fs::path config = o.work / (name + ".json");
  std::ofstream(config) << (share ? "{}" : R"({"share_prefixes": false})");
  // The feature cache is built once, outside the timing (a SLAM with its own front end pays it
  // in every run; orbvo pays it once per sequence).
  const std::string command = maskfarm + " annotate " + (o.work / "dataset").string() + " --db " + db.string() +
                              " --cache " + (o.work / "cache").string() + " --config " + config.string() +
                              " --jobs " + std::to_string(o.jobs) + " 2> " + log.string();
  const auto start = std::chrono::steady_clock::now();
  Run(command);
  Job job;
  job.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const maskfarm::Database database(db.string(), maskfarm::Database::Mode::kReadOnly);
  const auto label = database.FindLabel(o.scenario);
  job.label = label ? label->mask : "";
  long runs = 0;
  std::printf("%s (%s, %d frames, %d jobs):\n", name.c_str(), o.scenario.c_str(), o.frames, o.jobs);
  for (const auto& [stage, t] : StageTimes(log)) {
    const double frames = static_cast<double>(t.runs) * o.frames;
    std::printf("  %-8s %5ld runs  %9.0f frames  %7.1f s wall  %6.0f frames/s/core\n", stage.c_str(), t.runs, frames,
                t.seconds, t.seconds > 0 ? frames / (t.seconds * o.jobs) : 0.0);
    runs += t.runs;
  }
  std::printf("  all      %5ld runs  %9.0f frames  %7.1f s wall  %6.0f frames/s/core (target: under 600 s: %s)\n",
              runs, static_cast<double>(runs) * o.frames, job.wall,
              static_cast<double>(runs) * o.frames / (job.wall * o.jobs), job.wall < 600 ? "met" : "MISSED");
  return job;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  const std::string maskfarm = MASKFARM_BINARY;
  const fs::path sequence = o.work / "dataset" / o.scenario;
  fs::create_directories(o.work / "dataset");
  if (!fs::exists(sequence / "synth.json")) {
    Run(maskfarm + " synth --scenario " + o.scenario + " --seed 1 --frames " + std::to_string(o.frames) +
        " --force --out " + sequence.string() + " 2>/dev/null");
  }
  const Job shared = Annotate(o, maskfarm, "shared", true);
  if (o.unshared) {
    const Job unshared = Annotate(o, maskfarm, "unshared", false);
    std::printf("shared prefixes: %.1f s against %.1f s unshared (%.2fx); labels %s\n", shared.wall, unshared.wall,
                unshared.wall / shared.wall, shared.label == unshared.label ? "identical" : "DIFFER");
    if (shared.label != unshared.label) return 1;
  }
  std::printf("report: maskfarm report --db %s --out DIR\n", (o.work / "shared.sqlite").string().c_str());
  return 0;
}
