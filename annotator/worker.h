#pragma once
// The worker side of the farm: the loop a `maskfarm worker` process runs. It reads one task at a
// time, runs the SLAM, scores the run and answers one reply (annotator/run_protocol.h), framed on
// dedicated descriptors (annotator/frame_protocol.h).

#include <string>

namespace maskfarm {

struct WorkerOptions {
  std::string sequence;  // sequence folder
  std::string config;    // the farm config file the coordinator wrote
  std::string mode;      // rgbd, stereo or mono
  std::string cache;     // feature cache (orbvo)
  std::string workdir;   // scratch folder of the sequence
  std::string rectified;  // the rectified copy of an unrectified stereo pair (RectifyStereo); empty: none
  double lambda = 0.0;   // USM, 1/m
};

// Serves tasks from `task_fd` until it ends, replying on `reply_fd`. A task that fails (the run
// throws) gets an error reply and the loop goes on. Throws on input that breaks every run
// (unreadable sequence, config or cache): the coordinator stops the job rather than record every
// run as failed.
void ServeRuns(const WorkerOptions& options, int task_fd, int reply_fd);

}  // namespace maskfarm
