#pragma once
// The worker side of the farm: the loop a `maskfarm worker` process runs. It reads one task line
// at a time, runs the SLAM, scores the run and answers one reply line (annotator/run_protocol.h).

#include <iosfwd>
#include <string>

namespace maskfarm {

struct WorkerOptions {
  std::string sequence;  // sequence folder
  std::string config;    // the farm config file the coordinator wrote
  std::string mode;      // rgbd, stereo or mono
  std::string cache;     // feature cache (orbvo)
  std::string workdir;   // scratch folder of the sequence
  double lambda = 0.0;   // USM, 1/m
};

// Serves tasks until `tasks` ends. Throws on input that breaks every run (unreadable sequence,
// config or cache): the coordinator stops the job rather than record every run as failed.
void ServeRuns(const WorkerOptions& options, std::istream& tasks, std::ostream& replies);

}  // namespace maskfarm
