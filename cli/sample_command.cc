#include "cli/command_line.h"
#include "sampler/mask_sampler.h"

#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

int SampleCommand(const std::vector<std::string>& args) {
  po::options_description options("sample options");
  options.add_options()
      ("length", po::value<int>()->required(), "l, the number of frames")
      ("k0", po::value<int>()->required(), "minimum length of a run of 0s (keep)")
      ("k1", po::value<int>()->required(), "minimum length of a run of 1s (mask)")
      ("classes", po::value<int>()->default_value(1), "p, the number of classes")
      ("count", po::value<long long>()->required(), "q, the number of masks to draw")
      ("seed", po::value<unsigned long long>()->default_value(0), "random seed")
      ("sequence", po::value<std::string>()->default_value(""),
       "sequence name; part of the random key, as in the farm")
      ("first", po::value<unsigned long long>()->default_value(0), "index of the first sample");
  return RunCommand(
      "sample", "--length L --k0 A --k1 B --classes P --count Q --seed S", options, args,
      [](const po::variables_map& v) {
        SamplerOptions sampler_options;
        sampler_options.space = {v["length"].as<int>(), v["k0"].as<int>(), v["k1"].as<int>()};
        sampler_options.classes = v["classes"].as<int>();
        sampler_options.seed = v["seed"].as<unsigned long long>();
        const long long count = v["count"].as<long long>();
        if (count < 0) throw po::error("--count must be >= 0");
        const MaskSampler sampler(sampler_options);
        const std::string sequence = v["sequence"].as<std::string>();
        const uint64_t first = v["first"].as<unsigned long long>();
        // Chunks keep memory bounded for large counts while sampling in parallel.
        constexpr uint64_t kChunk = 256;
        for (uint64_t begin = 0; begin < static_cast<uint64_t>(count); begin += kChunk) {
          const uint64_t n = std::min<uint64_t>(kChunk, static_cast<uint64_t>(count) - begin);
          for (const TemporalMask& mask : sampler.SampleRange(sequence, first + begin, n)) {
            std::cout << FormatMaskLine(mask) << "\n";
          }
        }
        return kExitOk;
      });
}

}  // namespace maskfarm
