// The module structure the README's layout table claims, read from the sources: which module's
// headers each module includes. (CMakeLists.txt checks the same of the libraries' link lines.)
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

namespace fs = std::filesystem;

namespace {

// Module -> the project modules its sources may include (itself always).
const std::map<std::string, std::set<std::string>>& AllowedIncludes() {
  static const std::map<std::string, std::set<std::string>> allowed = {
      {"core", {}},
      {"sampler", {"core"}},
      {"aggregator", {"core"}},
      {"db", {"core"}},
      {"evaluation", {"core"}},
      {"synth", {"core"}},
      {"dataset", {"core", "evaluation"}},
      {"orbvo", {"core", "dataset"}},
      {"slam_runner", {"core", "evaluation", "dataset", "orbvo"}},
      {"annotator", {"core", "sampler", "aggregator", "db", "evaluation", "dataset", "orbvo", "slam_runner"}},
      {"results", {"core", "db", "dataset", "sampler", "aggregator", "annotator"}},
      {"cli", {"core", "sampler", "evaluation", "synth", "dataset", "orbvo", "slam_runner", "annotator", "results"}},
  };
  return allowed;
}

std::vector<fs::path> Sources(const std::string& module) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(fs::path(MASKFARM_SOURCE_DIR) / module)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".h" || ext == ".cc") files.push_back(entry.path());
  }
  return files;
}

}  // namespace

TEST_CASE("layout: each module includes only the modules the README allows", "[layout]") {
  const std::regex project_include(R"re(^\s*#\s*include\s*"([a-z_]+)/[^"]+")re");
  for (const auto& [module, allowed] : AllowedIncludes()) {
    const auto files = Sources(module);
    REQUIRE_FALSE(files.empty());
    for (const fs::path& file : files) {
      std::ifstream in(file);
      std::string line;
      int number = 0;
      while (std::getline(in, line)) {
        ++number;
        std::smatch match;
        if (!std::regex_search(line, match, project_include)) continue;
        const std::string used = match[1];
        INFO(file.string() << ":" << number << ": " << line);
        CHECK((used == module || allowed.count(used) == 1));
      }
    }
  }
}

TEST_CASE("layout: the GPL adapters are never part of maskfarm's build", "[layout]") {
  // adapters/orbslam2 links ORB-SLAM2 (GPLv3): a project of its own, never added to maskfarm's
  // CMake tree, and no maskfarm source includes from it.
  std::ifstream root(fs::path(MASKFARM_SOURCE_DIR) / "CMakeLists.txt");
  const std::string text((std::istreambuf_iterator<char>(root)), std::istreambuf_iterator<char>());
  REQUIRE(text.find("adapters") == std::string::npos);
  for (const auto& entry : fs::recursive_directory_iterator(MASKFARM_SOURCE_DIR)) {
    const std::string path = entry.path().string();
    if (!entry.is_regular_file() || path.find("/adapters/") != std::string::npos || path.find("/build") != std::string::npos ||
        path.find("/.git/") != std::string::npos) {
      continue;
    }
    const std::string ext = entry.path().extension().string();
    if (ext != ".cc" && ext != ".h") continue;
    std::ifstream in(entry.path());
    for (std::string line; std::getline(in, line);) {
      INFO(path << ": " << line);
      CHECK((line.rfind("#include", 0) != 0 || line.find("adapters/") == std::string::npos));
    }
  }
  REQUIRE(fs::exists(fs::path(MASKFARM_SOURCE_DIR) / "adapters" / "orbslam2" / "COPYING"));
}

TEST_CASE("layout: every module folder is in the table, and no annotator or orbvo file exceeds 400 lines",
          "[layout]") {
  for (const auto& entry : fs::directory_iterator(MASKFARM_SOURCE_DIR)) {
    if (!entry.is_directory() || !fs::exists(entry.path() / "CMakeLists.txt")) continue;
    const std::string name = entry.path().filename().string();
    if (name == "tests" || name == "bench" || name == "build") continue;
    INFO("module folder " << name);
    CHECK(AllowedIncludes().count(name) == 1);
  }
  for (const std::string module : {"annotator", "orbvo"}) {
    for (const fs::path& file : Sources(module)) {
      std::ifstream in(file);
      long lines = 0;
      for (std::string line; std::getline(in, line);) ++lines;
      INFO(file.string() << ": " << lines << " lines");
      CHECK(lines <= 400);
    }
  }
}
