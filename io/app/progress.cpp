#include "io/app/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <string>

#include <fmt/format.h>

namespace blunt::app {

Progress::Progress(std::FILE* out, double t_end, bool enabled)
    : out_(out), t_end_(t_end), enabled_(enabled), tty_(isatty(fileno(out)) != 0) {}

void Progress::update(double t, std::int64_t cycle, double dt, double wall) {
  if (!enabled_) return;
  const double period = tty_ ? 0.2 : 10.0;  // s of wall time between updates
  if (wall - last_wall_ < period) return;
  last_wall_ = wall;
  const double frac = t_end_ > 0.0 ? std::clamp(t / t_end_, 0.0, 1.0) : 0.0;
  const double eta = frac > 0.0 ? wall * (1.0 - frac) / frac : 0.0;
  if (tty_) {
    constexpr int width = 30;
    const int fill = static_cast<int>(frac * width);
    const std::string bar = std::string(static_cast<std::size_t>(fill), '#') +
                            std::string(static_cast<std::size_t>(width - fill), '.');
    fmt::print(out_, "\r[{}] {:5.1f}%  t = {:.4e} s  cycle {}  dt = {:.3e} s  ETA {:.0f} s ", bar,
               100.0 * frac, t, cycle, dt, eta);
    std::fflush(out_);
    drawn_ = true;
  } else {
    fmt::print(
        out_,
        "progress: {:5.1f}%  t = {:.4e} s  cycle {}  dt = {:.3e} s  wall {:.1f} s  ETA {:.0f} s\n",
        100.0 * frac, t, cycle, dt, wall, eta);
  }
}

void Progress::finish() {
  if (drawn_) fmt::print(out_, "\n");
  drawn_ = false;
}

}  // namespace blunt::app
