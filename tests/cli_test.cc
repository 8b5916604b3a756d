// Runs the maskfarm executable as a user would and checks its output and exit codes.
#include "sampler/temporal_mask.h"

#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace {

struct Result {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

Result Run(const std::string& arguments) {
  const std::string command = std::string(MASKFARM_BINARY) + " " + arguments + " 2>&1";
  Result result;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

}  // namespace

TEST_CASE("maskfarm --help, --version and command help", "[cli]") {
  const Result help = Run("--help");
  REQUIRE(help.exit_code == 0);
  REQUIRE_THAT(help.out, Catch::Contains("usage: maskfarm <command>"));
  REQUIRE_THAT(help.out, Catch::Contains("count"));
  REQUIRE(Run("--version").out.rfind("maskfarm ", 0) == 0);
  const Result count_help = Run("count --help");
  REQUIRE(count_help.exit_code == 0);
  REQUIRE_THAT(count_help.out, Catch::Contains("--k0"));
}

TEST_CASE("unknown commands and bad options: one-line error, usage, exit 2", "[cli]") {
  const Result unknown = Run("frobnicate");
  REQUIRE(unknown.exit_code == 2);
  REQUIRE(FirstLine(unknown.out) == "maskfarm: error: unknown command 'frobnicate'");
  REQUIRE_THAT(unknown.out, Catch::Contains("usage:"));
  const Result bad = Run("count --length 7 --k0 2 --k1 3 --bogus");
  REQUIRE(bad.exit_code == 2);
  REQUIRE_THAT(FirstLine(bad.out), Catch::StartsWith("maskfarm count: error:"));
  REQUIRE_THAT(FirstLine(bad.out), Catch::Contains("bogus"));
  const Result missing = Run("count --length 7 --k0 2");
  REQUIRE(missing.exit_code == 2);
  REQUIRE_THAT(FirstLine(missing.out), Catch::Contains("k1"));
  REQUIRE(Run("count --length seven --k0 2 --k1 3").exit_code == 2);
  REQUIRE(Run("").exit_code == 2);
}

TEST_CASE("maskfarm count prints |E| as one decimal line", "[cli]") {
  const Result r = Run("count --length 7 --k0 2 --k1 3");
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.out == "9\n");
  const Result big = Run("count --length 300 --k0 1 --k1 1");
  REQUIRE(big.out ==
          "2037035976334486086268445688409378161051468393665936250636140449354381299763336706183"
          "397376\n");
}

TEST_CASE("maskfarm count and sample: empty spaces and bad k are errors, exit 1", "[cli]") {
  const Result r = Run("sample --length 3 --k0 5 --k1 5 --count 1 --seed 1");
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("is empty"));
  REQUIRE(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  REQUIRE(Run("count --length 10 --k0 0 --k1 3").exit_code == 1);
  REQUIRE(Run("count --length 3 --k0 5 --k1 5").out == "0\n");
}

TEST_CASE("maskfarm sample prints Q JSON lines of P strings of length L, all in E", "[cli]") {
  const Result r = Run("sample --length 120 --k0 10 --k1 15 --classes 3 --count 25 --seed 9");
  REQUIRE(r.exit_code == 0);
  std::istringstream lines(r.out);
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    const maskfarm::TemporalMask mask = maskfarm::ParseMaskLine(line);
    REQUIRE(mask.frames == 120);
    REQUIRE(mask.classes == 3);
    for (int c = 0; c < 3; ++c) REQUIRE(maskfarm::ColumnRespectsRuns(mask, c, 10, 15));
    ++count;
  }
  REQUIRE(count == 25);
  // Same seed, same output; another seed, other masks.
  REQUIRE(Run("sample --length 120 --k0 10 --k1 15 --classes 3 --count 25 --seed 9").out == r.out);
  REQUIRE(Run("sample --length 120 --k0 10 --k1 15 --classes 3 --count 25 --seed 10").out != r.out);
}
