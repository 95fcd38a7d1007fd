// engine/history.hpp -- time histories: the energy balance at every sample plus chosen probes
// (node-set mean displacement and velocity, node-set reaction force, element-set mean stress:
// volume-weighted, hexahedra and shells, a shell's stress its mean through the thickness in
// global axes).
// Each column has a name and a unit; the io layer writes them (CSV header "name [unit]").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/solver.hpp"

namespace blunt {

enum class ProbeKind { Displacement, Velocity, Reaction, Stress, Rigid, Sph };

struct HistoryProbe {
  ProbeKind kind = ProbeKind::Displacement;
  int set = -1;                 // node set (element set for Stress, rigid body for Rigid)
  std::vector<int> components;  // 0..2 (x y z) or 0..5 (xx yy zz xy yz zx)
  std::string label;            // column prefix, e.g. the set name
};

struct HistoryColumn {
  std::string name;
  std::string unit;
};

class HistoryRecorder {
 public:
  HistoryRecorder();
  void add_probe(const HistoryProbe& p);
  const std::vector<HistoryColumn>& columns() const { return columns_; }
  // Appends one row at the solver's current time t_n; returns the energy balance it recorded.
  EnergyBalance sample(Solver& s);
  std::size_t num_rows() const { return columns_.empty() ? 0 : data_.size() / columns_.size(); }
  const std::vector<double>& data() const { return data_; }  // row-major
  double at(std::size_t row, std::size_t col) const { return data_[row * columns_.size() + col]; }
  // Replaces the recorded rows (row-major, a multiple of the column count: a checkpoint's rows,
  // io/checkpoint.hpp); std::invalid_argument otherwise.
  void restore_rows(std::vector<double> data);
  // Index of a column by name, or -1.
  int column(const std::string& name) const;

 private:
  std::vector<HistoryColumn> columns_;
  std::vector<HistoryProbe> probes_;
  std::vector<double> data_;
};

}  // namespace blunt
