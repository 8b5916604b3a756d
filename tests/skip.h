#pragma once
// A test that cannot run here says why, and CTest counts it as skipped, not passed: the marker
// below is every test's SKIP_REGULAR_EXPRESSION (tests/CMakeLists.txt). Under CI (CI=true) a test
// that CI must be able to run fails instead of skipping.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

inline bool UnderCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

// Call, then return from the test case.
#define MASKFARM_SKIP(reason)                                      \
  do {                                                             \
    if (UnderCi()) FAIL("CI=true, but this test cannot run: " << reason); \
    WARN("maskfarm test skipped: " << reason);                     \
  } while (false)
