// engine/executor.hpp -- runs a pass body over a fixed set of task indices, serially or with
// oneTBB, and times every pass by name.
//
// Determinism: the work of a pass is cut into chunks fixed by the model (not by the thread count)
// and each chunk writes only its own outputs and partial sums, so the thread count never changes
// a result. This file and executor.cpp are the only code that knows TBB.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace blunt {

struct PassStat {
  std::string name;
  std::int64_t calls = 0;
  double seconds = 0.0;
};

class Executor {
 public:
  // threads <= 1: serial loop in the calling thread; otherwise a TBB arena of that many threads,
  // each pass with its own affinity partitioner (chunk->thread mapping replayed, work stealing
  // kept).
  explicit Executor(int threads = 1);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  int threads() const { return threads_; }
  // Returns the id of a named pass timer (created on first use).
  int pass_id(const std::string& name);
  // Runs body(i) for every i in [0, n), timed under pass id.
  void run(int pass, std::size_t n, const std::function<void(std::size_t)>& body);
  // Adds wall time to a pass that is not run through run() (serial bookkeeping).
  void add_time(int pass, double seconds);
  const std::vector<PassStat>& stats() const { return stats_; }
  void reset_stats();

 private:
  int threads_;
  struct Arena;
  std::unique_ptr<Arena> arena_;
  std::vector<PassStat> stats_;
};

}  // namespace blunt
