#include "avhmm/io/thread_pool.h"

#include <gtest/gtest.h>

#include <vector>

namespace avhmm::io {
namespace {

TEST(ThreadPool, RunsEveryTaskExactlyOnce) {
  for (int threads : {1, 2, 7}) {
    std::vector<int> hits(1000, 0);
    parallel_for(static_cast<int>(hits.size()), [&](int i) { hits[i] += 1; }, threads);
    for (int h : hits) ASSERT_EQ(h, 1) << threads << " threads";
  }
  parallel_for(0, [](int) { FAIL(); });
}

}  // namespace
}  // namespace avhmm::io
