#pragma once
// Where the real datasets are: $SMURF_DATA_DIR (set by CMake to ../shared/data), and whether
// a test may skip when they are absent (never in CI).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace smurf::testing {

inline std::filesystem::path dataDir() {
  const char* env = std::getenv("SMURF_DATA_DIR");
  return env ? std::filesystem::path(env) : std::filesystem::path("../shared/data");
}

inline bool inCI() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

}  // namespace smurf::testing

// Skips the test when the data folder is absent outside CI; fails it in CI.
#define SMURF_REQUIRE_DATA(relative)                                                      \
  do {                                                                                    \
    const auto smurfDataPath = ::smurf::testing::dataDir() / (relative);                  \
    if (!std::filesystem::exists(smurfDataPath)) {                                        \
      if (::smurf::testing::inCI() || std::filesystem::exists(::smurf::testing::dataDir())) { \
        FAIL() << "missing dataset " << smurfDataPath;                                    \
      }                                                                                   \
      GTEST_SKIP() << "dataset folder " << ::smurf::testing::dataDir() << " is absent";   \
    }                                                                                     \
  } while (0)
