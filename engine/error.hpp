// engine/error.hpp -- the error types the solver and the readers throw.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace blunt {

// Bad input (scene, mesh, options): the message names the file, line and key or entity.
// The command-line tool exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A physical failure during a run (inverted or degenerate element, non-finite value).
// The command-line tool exits with code 3.
class SolverFailure : public std::runtime_error {
 public:
  SolverFailure(const std::string& what, std::int64_t cycle, double time)
      : std::runtime_error(what), cycle_(cycle), time_(time) {}
  std::int64_t cycle() const { return cycle_; }
  double time() const { return time_; }

 private:
  std::int64_t cycle_;
  double time_;
};

}  // namespace blunt
