#include "engine/executor.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <deque>

namespace blunt {

struct Executor::Arena {
  explicit Arena(int n) : arena(n) {}
  tbb::task_arena arena;
  // One affinity partitioner per pass: TBB replays the chunk->thread mapping of the pass's last
  // run (so a thread finds its elements and nodes in its own caches) but still steals work when
  // a thread falls behind (on a virtual machine a vCPU can stall for milliseconds).
  std::deque<tbb::affinity_partitioner> affinity;
};

Executor::Executor(int threads) : threads_(threads < 1 ? 1 : threads) {
  if (threads_ > 1) arena_ = std::make_unique<Arena>(threads_);
}

Executor::~Executor() = default;

int Executor::pass_id(const std::string& name) {
  for (std::size_t i = 0; i < stats_.size(); ++i)
    if (stats_[i].name == name) return static_cast<int>(i);
  stats_.push_back({name, 0, 0.0});
  return static_cast<int>(stats_.size() - 1);
}

void Executor::run(int pass, std::size_t n, const std::function<void(std::size_t)>& body) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!arena_ || n < 2) {  // why: nothing to share; skip the fork/join
    for (std::size_t i = 0; i < n; ++i) body(i);
  } else {
    arena_->arena.execute([&] {
      // The results do not depend on the mapping: chunks are fixed by the model.
      while (arena_->affinity.size() <= static_cast<std::size_t>(pass))
        arena_->affinity.emplace_back();
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, n, 1),
          [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
          },
          arena_->affinity[static_cast<std::size_t>(pass)]);
    });
  }
  const auto t1 = std::chrono::steady_clock::now();
  add_time(pass, std::chrono::duration<double>(t1 - t0).count());
}

void Executor::add_time(int pass, double seconds) {
  PassStat& s = stats_[static_cast<std::size_t>(pass)];
  ++s.calls;
  s.seconds += seconds;
}

void Executor::reset_stats() {
  for (auto& s : stats_) {
    s.calls = 0;
    s.seconds = 0.0;
  }
}

}  // namespace blunt
