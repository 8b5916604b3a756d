#pragma once
// The maskfarm command line: `maskfarm <command> [options]`, like git or colmap.
//
// Exit codes: 0 success, 1 the command failed (bad input data, an empty sample space, ...),
// 2 usage error (unknown command or option, missing or malformed value).

#include <boost/program_options.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace maskfarm {

struct CheckOptions;  // dataset/sequence_check.h

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

struct Command {
  std::string name;
  std::string summary;
  int (*run)(const std::vector<std::string>& args);
};

const std::vector<Command>& Commands();

// Entry point of the executable.
int MaskfarmMain(int argc, char** argv);

// Parses `args` against `options` (with --help added), then runs `body` on the parsed values.
// Handles --help, prints usage errors as one line plus the usage (exit 2), and failures of
// `body` as one line (exit 1).
int RunCommand(const std::string& name, const std::string& synopsis,
               boost::program_options::options_description options,
               const std::vector<std::string>& args,
               const std::function<int(const boost::program_options::variables_map&)>& body,
               const boost::program_options::positional_options_description* positional = nullptr);

// A comma-separated list of names (--sequences a,b): a usage error when it names nothing.
std::vector<std::string> SplitNames(const std::string& option, const std::string& text);

// An option's value through `parse` (ParseSensorMode, ...): what the parser refuses is a usage
// error naming the option.
template <typename Parse>
auto ParseOption(const boost::program_options::variables_map& values, const std::string& name, Parse parse) {
  try {
    return parse(values[name].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw boost::program_options::error("--" + name + ": " + e.what());
  }
}

// The options of what makes a sequence usable (maskfarm check's rules), shared by `check` and
// `annotate`; CheckOptionsFrom throws a usage error for a value the rules refuse.
void AddCheckOptions(boost::program_options::options_description& options);
CheckOptions CheckOptionsFrom(const boost::program_options::variables_map& values);

// Command implementations.
int CheckCommand(const std::vector<std::string>& args);
int CountCommand(const std::vector<std::string>& args);
int SampleCommand(const std::vector<std::string>& args);
int EvalCommand(const std::vector<std::string>& args);
int SynthCommand(const std::vector<std::string>& args);
int SlamCommand(const std::vector<std::string>& args);
int AnnotateCommand(const std::vector<std::string>& args);
int MergeCommand(const std::vector<std::string>& args);
int SlurmCommand(const std::vector<std::string>& args);
int ConfigCommand(const std::vector<std::string>& args);
int StatusCommand(const std::vector<std::string>& args);
int ExportCommand(const std::vector<std::string>& args);
int FramesCommand(const std::vector<std::string>& args);
int ReportCommand(const std::vector<std::string>& args);
int WorkerCommand(const std::vector<std::string>& args);

}  // namespace maskfarm
