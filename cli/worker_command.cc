// `maskfarm worker`: the process the farm runs SLAM runs in (started by the coordinator, not by
// people).
#include "annotator/frame_protocol.h"
#include "annotator/worker.h"
#include "cli/command_line.h"

namespace maskfarm {

namespace po = boost::program_options;

int WorkerCommand(const std::vector<std::string>& args) {
  po::options_description options("worker options (started by `maskfarm annotate`)");
  options.add_options()
      ("sequence", po::value<std::string>()->required(), "sequence directory")
      ("config", po::value<std::string>()->required(), "farm config file")
      ("mode", po::value<std::string>()->required(), "rgbd, stereo or mono")
      ("cache", po::value<std::string>()->default_value(""), "feature cache file (orbvo)")
      ("workdir", po::value<std::string>()->required(), "scratch folder")
      ("rectified", po::value<std::string>()->default_value(""), "rectified copy of an unrectified stereo pair")
      ("lambda", po::value<double>()->required(), "USM lambda, 1/m");
  return RunCommand("worker", "--sequence DIR --config FILE --mode M --workdir DIR --lambda X",
                    options, args, [](const po::variables_map& v) {
                      WorkerOptions worker;
                      worker.sequence = v["sequence"].as<std::string>();
                      worker.config = v["config"].as<std::string>();
                      worker.mode = v["mode"].as<std::string>();
                      worker.cache = v["cache"].as<std::string>();
                      worker.workdir = v["workdir"].as<std::string>();
                      worker.rectified = v["rectified"].as<std::string>();
                      worker.lambda = v["lambda"].as<double>();
                      ServeRuns(worker, kTaskFd, kReplyFd);
                      return kExitOk;
                    });
}

}  // namespace maskfarm
