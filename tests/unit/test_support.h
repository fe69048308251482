// Helpers shared by the unit tests: where ../shared is, and skipping when it is absent.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace avhmm::test {

// The read-only shared folder beside the checkout (data, peers), or "" when absent.
inline std::string shared_dir() {
  const std::filesystem::path dir = std::filesystem::path(AVHMM_SOURCE_DIR) / ".." / "shared";
  return std::filesystem::is_directory(dir) ? std::filesystem::canonical(dir).string() : std::string();
}

// Whether ../shared/RELATIVE exists (for suite set-up; tests skip with AVHMM_REQUIRE_SHARED).
inline bool shared_available(const std::string& relative) {
  const std::string dir = shared_dir();
  return !dir.empty() && std::filesystem::exists(dir + "/" + relative);
}

}  // namespace avhmm::test

// Skips the current test with a clear message when ../shared/RELATIVE is missing.
#define AVHMM_REQUIRE_SHARED(relative)                                                       \
  do {                                                                                       \
    const std::string avhmm_shared_ = ::avhmm::test::shared_dir();                           \
    if (avhmm_shared_.empty() || !std::filesystem::exists(avhmm_shared_ + "/" + (relative))) \
      GTEST_SKIP() << "needs ../shared/" << (relative) << " beside the checkout; not present"; \
  } while (0)
