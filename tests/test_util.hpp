// tests/test_util.hpp -- small helpers shared by the tests.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/aligned.hpp"
#include "engine/history.hpp"
#include "engine/solver.hpp"
#include "io/materials.hpp"

namespace blunt::test {

// Unit-cube corners in the hex node order of kernels/hex8.hpp.
inline constexpr double kXi[8] = {-1, 1, 1, -1, -1, 1, 1, -1};
inline constexpr double kEta[8] = {-1, -1, 1, 1, -1, -1, 1, 1};
inline constexpr double kZeta[8] = {-1, -1, -1, -1, 1, 1, 1, 1};

// A distorted hexahedron: the cube [0,1]^3 scaled, sheared and with corners perturbed by up to
// `amp` (fraction of the edge), deterministic for a seed.
inline void distorted_hex(unsigned seed, double amp, double x[8], double y[8], double z[8]) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-amp, amp);
  for (int a = 0; a < 8; ++a) {
    const double px = 0.5 * (1 + kXi[a]), py = 0.5 * (1 + kEta[a]), pz = 0.5 * (1 + kZeta[a]);
    x[a] = 2.0 * px + 0.3 * py + u(rng);
    y[a] = 1.5 * py + 0.2 * pz + u(rng);
    z[a] = 1.2 * pz + 0.1 * px + u(rng);
  }
}

// Distance in units in the last place between two doubles.
inline std::int64_t ulp_distance(double a, double b) {
  if (a == b) return 0;
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, 8);
  std::memcpy(&ib, &b, 8);
  if (ia < 0) ia = INT64_MIN - ia;
  if (ib < 0) ib = INT64_MIN - ib;
  return ia > ib ? ia - ib : ib - ia;
}

// Bitwise equality of two arrays (serial = threaded, restart = uninterrupted).
inline bool same_bits(const AlignedVector<double>& a, const AlignedVector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The nodes of m (indices) whose initial position satisfies keep(x, y, z).
template <class Pred>
std::vector<std::int32_t> nodes_where(const Model& m, Pred keep) {
  std::vector<std::int32_t> out;
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    if (keep(m.nodes.x0[i], m.nodes.y0[i], m.nodes.z0[i]))
      out.push_back(static_cast<std::int32_t>(i));
  return out;
}

// A prescribed-velocity condition: every node of `nodes` at velocity v on `dofs` (default: held
// at rest), and its shell rotations held at zero about rot_dofs.
inline VelocityBC velocity_bc(const std::string& name, std::uint8_t dofs,
                              const std::vector<std::int32_t>& nodes,
                              const std::array<double, 3>& v = {0.0, 0.0, 0.0},
                              std::uint8_t rot_dofs = 0) {
  VelocityBC bc;
  bc.name = name;
  bc.dofs = dofs;
  bc.rot_dofs = rot_dofs;
  bc.nodes = nodes;
  bc.vx.assign(nodes.size(), v[0]);
  bc.vy.assign(nodes.size(), v[1]);
  bc.vz.assign(nodes.size(), v[2]);
  return bc;
}

// Steps two solvers side by side (serial == threaded) for `cycles` cycles and asserts the same
// dt and nodal forces every cycle and the same energies every 10 cycles, bit for bit; `more`,
// when given, checks anything else after each cycle.
inline void expect_lockstep(Solver& s1, Solver& s2, int cycles,
                            const std::function<void(int)>& more = {}) {
  const NodeStore& n1 = s1.model().nodes;
  const NodeStore& n2 = s2.model().nodes;
  for (int c = 0; c < cycles; ++c) {
    s1.step();
    s2.step();
    ASSERT_EQ(s1.dt(), s2.dt()) << "cycle " << c;
    ASSERT_TRUE(same_bits(n1.fx, n2.fx)) << "cycle " << c;
    ASSERT_TRUE(same_bits(n1.fy, n2.fy)) << "cycle " << c;
    ASSERT_TRUE(same_bits(n1.fz, n2.fz)) << "cycle " << c;
    if (more) more(c);
    if (c % 10 == 0) {
      const EnergyBalance a = s1.energy(), b = s2.energy();
      ASSERT_EQ(a.kinetic, b.kinetic);
      ASSERT_EQ(a.internal, b.internal);
      ASSERT_EQ(a.hourglass, b.hourglass);
      ASSERT_EQ(a.external_work, b.external_work);
    }
  }
}

// 1-based line of the first line of text that contains needle (0 if none).
inline int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  int line = 1;
  for (std::size_t i = 0; i < at; ++i)
    if (text[i] == '\n') ++line;
  return line;
}

// text with the first occurrence of from replaced by to (from must occur).
inline std::string with(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the scene";
  if (at == std::string::npos) return text;
  std::string s = text;
  s.replace(at, from.size(), to);
  return s;
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// One column of a history, by name (a test failure when it does not exist).
inline std::vector<double> history_column(const HistoryRecorder& h, const std::string& name) {
  const int c = h.column(name);
  EXPECT_GE(c, 0) << name;
  std::vector<double> v;
  if (c < 0) return v;
  for (std::size_t r = 0; r < h.num_rows(); ++r) v.push_back(h.at(r, static_cast<std::size_t>(c)));
  return v;
}

// An entry of the shipped material library (scenes/materials/library.toml), read once.
inline const MaterialSpec& library_material(const std::string& name) {
  static const std::vector<MaterialSpec> all = read_material_library(default_material_library());
  for (const MaterialSpec& m : all)
    if (m.name == name) return m;
  throw std::runtime_error("no library material " + name);
}

// A fresh directory under the system's temporary directory, removed with the object.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix) {
    std::random_device rd;
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = std::filesystem::temp_directory_path() /
            (prefix + "_" + std::to_string(stamp) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int rc = -1;
  std::string output;  // stdout and stderr together
};

// Runs `exe args` (a shell command line) in dir; its exit code and output.
inline CommandResult run_in(const std::filesystem::path& dir, const std::string& exe,
                            const std::string& args) {
  const std::filesystem::path log = dir / "command_output.txt";
  const std::string cmd = "cd '" + dir.string() + "' && '" + exe + "' " + args + " > '" +
                          log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = read_file(log);
  std::filesystem::remove(log);
  return r;
}

}  // namespace blunt::test
