#include "engine/executor.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>

namespace blunt {

struct Executor::Arena {
  explicit Arena(int n) : arena(n) {}
  tbb::task_arena arena;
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
  if (!arena_) {
    for (std::size_t i = 0; i < n; ++i) body(i);
  } else {
    arena_->arena.execute([&] {
      // why static: every pass gives each thread the same contiguous share of the chunks, so the
      // elements a thread updates and the nodes it then integrates stay in that core's caches
      // (the results do not depend on it: chunks are fixed by the model).
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, n, 1),
          [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
          },
          tbb::static_partitioner());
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
