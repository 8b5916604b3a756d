#pragma once
// Locates ../shared (the reference data handed to the project) from the repository root. Where it
// is absent the tests that need it are skipped (tests/skip.h); under CI (CI=true) its absence is a
// failure.

#include "skip.h"

#include <filesystem>
#include <optional>
#include <string>

inline std::optional<std::string> SharedFile(const std::string& relative) {
  const std::filesystem::path path =
      std::filesystem::path(MASKFARM_SOURCE_DIR) / ".." / "shared" / relative;
  if (std::filesystem::exists(path)) return path.lexically_normal().string();
  MASKFARM_SKIP(path.string() << " not found (../shared is not beside this clone)");
  return std::nullopt;
}
