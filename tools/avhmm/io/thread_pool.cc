#include "avhmm/io/thread_pool.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace avhmm::io {

void parallel_for(int count, const std::function<void(int)>& body, int threads) {
  if (count <= 0) return;
  int workers = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  workers = std::min(workers, count);
  if (workers == 1) {
    for (int i = 0; i < count; ++i) body(i);
    return;
  }
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i = next.fetch_add(1); i < count; i = next.fetch_add(1)) body(i);
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

std::function<void(int, const std::function<void(int)>&)> make_parallel_for(int threads) {
  return [threads](int count, const std::function<void(int)>& body) { parallel_for(count, body, threads); };
}

}  // namespace avhmm::io
