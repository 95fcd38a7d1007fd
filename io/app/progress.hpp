// io/app/progress.hpp -- run progress: a live bar on a terminal (simulated time, cycle, dt,
// ETA), plain periodic lines otherwise (logs, CI).
#pragma once

#include <cstdint>
#include <cstdio>

namespace blunt::app {

class Progress {
 public:
  Progress(std::FILE* out, double t_end, bool enabled);
  void update(double t, std::int64_t cycle, double dt, double wall);
  void finish();

 private:
  std::FILE* out_;
  double t_end_;
  bool enabled_, tty_;
  double last_wall_ = -1e30;
  bool drawn_ = false;
};

}  // namespace blunt::app
