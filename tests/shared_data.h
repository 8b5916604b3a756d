#pragma once
// Locates ../shared (the reference data handed to the project) from the repository root. Where it
// is absent the tests that need it are skipped with a message; under CI (CI=true) its absence is a
// failure.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

inline std::optional<std::string> SharedFile(const std::string& relative) {
  const std::filesystem::path path =
      std::filesystem::path(MASKFARM_SOURCE_DIR) / ".." / "shared" / relative;
  if (std::filesystem::exists(path)) return path.lexically_normal().string();
  const char* ci = std::getenv("CI");
  if (ci && std::string(ci) == "true") {
    FAIL("CI=true but " << path.string() << " is missing: the reference data must be beside the "
                                           "repository as ../shared");
  }
  WARN("skipped: " << path.string() << " not found (../shared is not beside this clone)");
  return std::nullopt;
}
