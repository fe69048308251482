// A ParallelFor over this machine's cores for the core's algorithms (Baum-Welch's E-step
// and accumulation): the core never starts threads itself, because the wasm build has none.
#pragma once

#include <functional>

namespace avhmm::io {

// Runs body(0..count-1) on up to `threads` threads (0 = all cores) and returns when all
// are done. Tasks are handed out one at a time, so uneven sequence lengths balance.
void parallel_for(int count, const std::function<void(int)>& body, int threads = 0);

// parallel_for bound to a thread count, in the shape of avhmm::ParallelFor.
std::function<void(int, const std::function<void(int)>&)> make_parallel_for(int threads = 0);

}  // namespace avhmm::io
