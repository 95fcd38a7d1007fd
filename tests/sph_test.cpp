// SPH foundations (issue 5): the smoothing kernels (kernels/sph_kernel.hpp), the particle store
// and its permutation (engine/particles.hpp), the cell-grid neighbour search
// (engine/sph_neighbours.hpp) and the lattice fills (scenes/particle_fill.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "engine/error.hpp"
#include "engine/executor.hpp"
#include "engine/particles.hpp"
#include "engine/simd.hpp"
#include "engine/sph_neighbours.hpp"
#include "kernels/sph_kernel.hpp"
#include "scenes/particle_fill.hpp"
#include "test_util.hpp"

namespace blunt {
namespace {

constexpr SphKernel kKernels[] = {SphKernel::CubicSpline, SphKernel::WendlandC2};

// Lattice sums of an interior particle of a cubic lattice, for h/dx = 1.2, 1.5, 2.0: the
// deviations from 1 of sum_j W_ij dx^3 and of the diagonal of sum_j (x_j - x_i) (x) grad_i W_ij
// dx^3 (the off-diagonal terms vanish by symmetry). Computed independently (a Python script with
// the piecewise forms of the header comment written out, not this code), so LatticeSumIsOne and
// GradientMomentIsIdentity check every kernel value at the lattice distances to 1e-9. The
// deviations are properties of the kernels on a lattice, not round-off: Wendland C2
// over-estimates the density at small h/dx (a bias of the Wendland kernels discussed by Dehnen &
// Aly 2012), and not every sum is within 1e-3 (or the moment within 1e-2) at h/dx = 1.2 and 1.5;
// the bounds below are the ones each kernel meets, with the measured deviation under them.
constexpr double kRatios[] = {1.2, 1.5, 2.0};
constexpr double kSumDev[2][3] = {
    {0.0008095483584362739, 0.0017947053504037136, 7.918179542421022e-05},
    {0.017456925633476228, 0.0031410828249116562, 0.0005486164045418462}};
constexpr double kSumBound[2][3] = {{1e-3, 2e-3, 1e-4}, {2e-2, 4e-3, 1e-3}};
constexpr double kMomentDev[2][3] = {
    {-0.0183114329200298, 0.01012281011153, -0.0000493462572586},
    {-0.0147707260818202, 0.0006193001372736, -0.0005872911196734}};
constexpr double kMomentBound[2][3] = {{2e-2, 1.1e-2, 1e-4}, {1.5e-2, 1e-3, 1e-3}};

TEST(SphKernel, LatticeSumIsOne) {
  const double dx = 1e-3;  // m
  for (int k = 0; k < 2; ++k) {
    for (int r = 0; r < 3; ++r) {
      const double h = kRatios[r] * dx;
      const int n = 5;
      double sum = 0.0;
      for (int i = -n; i <= n; ++i)
        for (int j = -n; j <= n; ++j)
          for (int l = -n; l <= n; ++l) {
            const double d = dx * std::sqrt(static_cast<double>(i * i + j * j + l * l));
            sum += sph_w(kKernels[k], d, h) * dx * dx * dx;
          }
      SCOPED_TRACE(std::string(sph_kernel_name(kKernels[k])) + " h/dx " +
                   std::to_string(kRatios[r]));
      EXPECT_NEAR(sum - 1.0, kSumDev[k][r], 1e-9);
      EXPECT_LT(std::abs(sum - 1.0), kSumBound[k][r]);
    }
  }
}

TEST(SphKernel, IntegratesToOneOverTheSupport) {
  // 4 pi int_0^{2h} W r^2 dr by composite Simpson on [0, h] and [h, 2h] (the cubic spline's
  // pieces), 2000 intervals each: error ~1e-14 for these polynomials.
  for (const SphKernel k : kKernels) {
    for (const double h : {1e-3, 0.7, 2.5}) {
      double integral = 0.0;
      const int m = 2000;
      for (int piece = 0; piece < 2; ++piece) {
        const double a = piece * h, step = h / m;
        double s = 0.0;
        for (int i = 0; i <= m; ++i) {
          const double r = a + i * step;
          const double wgt = (i == 0 || i == m) ? 1.0 : (i % 2 ? 4.0 : 2.0);
          s += wgt * sph_w(k, r, h) * r * r;
        }
        integral += 4.0 * std::numbers::pi * s * step / 3.0;
      }
      EXPECT_NEAR(integral, 1.0, 1e-9) << sph_kernel_name(k) << " h " << h;
      // compact support: exactly zero beyond 2 h (at r = 2 h too where q is exact, below)
      for (const double q : {2.0000001, 2.5, 10.0}) {
        EXPECT_EQ(sph_w(k, q * h, h), 0.0);
        EXPECT_EQ(sph_dw_dr(k, q * h, h), 0.0);
      }
      EXPECT_EQ(sph_w(k, 1.0, 0.5), 0.0);
      EXPECT_EQ(sph_dw_dr(k, 1.0, 0.5), 0.0);
      EXPECT_GT(sph_w(k, 1.999 * h, h), 0.0);
      EXPECT_LT(sph_dw_dr(k, 1.999 * h, h), 0.0);
    }
  }
}

TEST(SphKernel, GradientIsAntisymmetricAndMatchesFiniteDifferences) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.2e-3, 2.2e-3);
  const double h = 1.1e-3;
  for (const SphKernel k : kKernels) {
    // antisymmetry, exact: grad_i W(x_i - x_j) = -grad_j ... = -grad W(x_j - x_i)
    for (int t = 0; t < 1000; ++t) {
      const Vec3<double> xi{u(rng), u(rng), u(rng)}, xj{u(rng), u(rng), u(rng)};
      const Vec3<double> gij = sph_grad_w(k, xi - xj, h), gji = sph_grad_w(k, xj - xi, h);
      EXPECT_EQ(gij.x, -gji.x);
      EXPECT_EQ(gij.y, -gji.y);
      EXPECT_EQ(gij.z, -gji.z);
    }
    // dW/dr against central differences of W over q in (0, 2), both pieces of the spline
    for (int s = 1; s < 40; ++s) {
      const double q = 0.05 * s, r = q * h, eps = 1e-6 * h;
      const double fd = (sph_w(k, r + eps, h) - sph_w(k, r - eps, h)) / (2 * eps);
      const double an = sph_dw_dr(k, r, h);
      EXPECT_NEAR(an, fd, 1e-6 * std::abs(an)) << sph_kernel_name(k) << " q " << q;
    }
    // the 3-D gradient, component by component
    for (int t = 0; t < 50; ++t) {
      const Vec3<double> d{0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)};
      const Vec3<double> g = sph_grad_w(k, d, h);
      const double eps = 1e-7 * h;
      const double c[3] = {d.x, d.y, d.z};
      const double gc[3] = {g.x, g.y, g.z};
      for (int a = 0; a < 3; ++a) {
        double p[3] = {c[0], c[1], c[2]}, m[3] = {c[0], c[1], c[2]};
        p[a] += eps;
        m[a] -= eps;
        const double wp = sph_w(k, std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]), h);
        const double wm = sph_w(k, std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]), h);
        const double fd = (wp - wm) / (2 * eps);
        const double scale = std::sqrt(gc[0] * gc[0] + gc[1] * gc[1] + gc[2] * gc[2]);
        EXPECT_NEAR(gc[a], fd, 1e-6 * scale) << sph_kernel_name(k) << " component " << a;
      }
    }
  }
}

TEST(SphKernel, GradientMomentIsIdentity) {
  // sum_j V_j (x_j - x_i) (x) grad_i W_ij = I (equivalently sum_j V_j (x_i - x_j) (x) grad_i W_ij
  // = -I), the condition for the SPH gradient of a linear field to be exact.
  const double dx = 2e-3;
  for (int k = 0; k < 2; ++k) {
    for (int r = 0; r < 3; ++r) {
      const double h = kRatios[r] * dx;
      double m[3][3] = {};
      const int n = 5;
      for (int i = -n; i <= n; ++i)
        for (int j = -n; j <= n; ++j)
          for (int l = -n; l <= n; ++l) {
            const Vec3<double> xji{i * dx, j * dx, l * dx};                 // x_j - x_i
            const Vec3<double> g = sph_grad_w(kKernels[k], -1.0 * xji, h);  // grad_i W_ij
            const double a[3] = {xji.x, xji.y, xji.z}, b[3] = {g.x, g.y, g.z};
            for (int p = 0; p < 3; ++p)
              for (int q = 0; q < 3; ++q) m[p][q] += a[p] * b[q] * dx * dx * dx;
          }
      SCOPED_TRACE(std::string(sph_kernel_name(kKernels[k])) + " h/dx " +
                   std::to_string(kRatios[r]));
      for (int p = 0; p < 3; ++p) {
        EXPECT_NEAR(m[p][p] - 1.0, kMomentDev[k][r], 1e-9);
        EXPECT_LT(std::abs(m[p][p] - 1.0), kMomentBound[k][r]);
        for (int q = 0; q < 3; ++q) {
          if (q != p) {
            EXPECT_NEAR(m[p][q], 0.0, 1e-12);
          }
        }
      }
    }
  }
}

// Bitwise: the kernels use only +, -, *, /, sqrt (correctly rounded in both paths), select/max
// (exact) and fma (fused in both paths, kernels/math.hpp and engine/simd.hpp), all in the same
// order under -ffp-contract=off, so there is no reason for a single ulp of difference.
TEST(SphKernel, BatchEqualsScalarBitwise) {
  using simd::Batch;
  constexpr std::size_t W = simd::kLanes;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uq(0.0, 2.6), uh(0.5e-3, 3e-3);
  for (const SphKernel k : kKernels) {
    for (int t = 0; t < 200; ++t) {
      alignas(64) double r2[W], h[W], w[W], f[W];
      for (std::size_t l = 0; l < W; ++l) {
        h[l] = uh(rng);
        const double q = l != 0 ? uq(rng) : t == 0 ? 0.0 : t == 1 ? 2.0 : uq(rng);
        r2[l] = (q * h[l]) * (q * h[l]);
      }
#if BLUNT_ENABLE_SIMD
      const SphKernelValue<Batch> v =
          sph_kernel(k, Batch::load_aligned(r2), Batch::load_aligned(h));
      v.w.store_aligned(w);
      v.dw_r.store_aligned(f);
#else
      const SphKernelValue<Batch> v = sph_kernel(k, r2[0], h[0]);
      w[0] = v.w;
      f[0] = v.dw_r;
#endif
      for (std::size_t l = 0; l < W; ++l) {
        const SphKernelValue<double> s = sph_kernel(k, r2[l], h[l]);
        EXPECT_EQ(std::memcmp(&s.w, &w[l], sizeof(double)), 0) << s.w << " vs " << w[l];
        EXPECT_EQ(std::memcmp(&s.dw_r, &f[l], sizeof(double)), 0) << s.dw_r << " vs " << f[l];
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// neighbour search

// n particles: two thirds uniform in a 20 x 15 x 10 mm box, one third in a cluster of an eighth
// of its volume (5 times denser), h = 1.3 times the mean spacing +-20 %: about 80 neighbours
// per particle outside the cluster and 400 inside.
ParticleStore random_particles(std::size_t n, unsigned seed) {
  const double h0 = 1.3 * std::cbrt(0.02 * 0.015 * 0.01 / static_cast<double>(n));
  ParticleStore ps;
  ps.resize(n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = i % 3 == 0 ? 0.5 : 1.0;  // every third particle in the cluster
    ps.x[i] = 0.02 * s * u(rng);
    ps.y[i] = 0.015 * s * u(rng);
    ps.z[i] = 0.01 * s * u(rng);
    ps.h[i] = h0 * (0.8 + 0.4 * u(rng));
    ps.mass[i] = 1.0 + static_cast<double>(i);
    ps.ext_id[i] = 1000 + static_cast<std::int64_t>(i);
  }
  return ps;
}

std::vector<std::vector<std::int32_t>> brute_force(const ParticleStore& ps, double radius) {
  const std::size_t n = ps.size();
  std::vector<std::vector<std::int32_t>> out(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const double dx = ps.x[i] - ps.x[j], dy = ps.y[i] - ps.y[j], dz = ps.z[i] - ps.z[j];
      if (j != i && dx * dx + dy * dy + dz * dz < radius * radius)
        out[i].push_back(static_cast<std::int32_t>(j));
    }
  return out;
}

// The lists of nb (built on ps) hold brute force's pairs, each list in the cell order of its
// entries (by cell key, then index: the order of sort_permutation() on the same positions).
void expect_equal_lists(const SphNeighbours& nb, const ParticleStore& ps) {
  const auto ref = brute_force(ps, nb.radius());
  ASSERT_EQ(nb.size(), ps.size());
  ASSERT_EQ(nb.ptr().size(), ps.size() + 1);
  SphNeighbours probe(nb.params());
  const auto perm = probe.sort_permutation(ps);
  std::vector<std::size_t> rank(ps.size());
  for (std::size_t k = 0; k < perm.size(); ++k) rank[static_cast<std::size_t>(perm[k])] = k;
  std::size_t total = 0, out_of_index_order = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto l = nb.neighbours(i);
    std::vector<std::int32_t> v(l.begin(), l.end());
    for (std::size_t k = 1; k < v.size(); ++k) {
      ASSERT_LT(rank[static_cast<std::size_t>(v[k - 1])], rank[static_cast<std::size_t>(v[k])])
          << "particle " << i << ": entries " << k - 1 << " and " << k << " not in cell order";
      out_of_index_order += v[k - 1] > v[k] ? 1 : 0;
    }
    std::sort(v.begin(), v.end());
    ASSERT_EQ(v, ref[i]) << "particle " << i;
    total += ref[i].size();
  }
  EXPECT_EQ(nb.num_entries(), total);
  // in a cell-sorted store the cell order is the index order
  bool cell_sorted = true;
  for (std::size_t k = 0; k < perm.size() && cell_sorted; ++k)
    cell_sorted = perm[k] == static_cast<std::int32_t>(k);
  if (cell_sorted) {
    EXPECT_EQ(out_of_index_order, 0u);
  }
}

double h_max(const ParticleStore& ps) { return *std::max_element(ps.h.begin(), ps.h.end()); }

TEST(SphNeighbours, EqualBruteForce) {
  Executor ex(1);
  ParticleStore ps = random_particles(3000, 1);
  const double skin = 0.1 * h_max(ps);
  // unsorted store (the lists in cell order, not ascending); cells of R, R / 2 (the default, 0)
  // and 0.3 R (reach 4)
  for (const double cell_frac : {1.0, 0.0, 0.3}) {
    NeighbourParams np;
    np.skin = skin;
    SphNeighbours probe(np);
    probe.build(ps, ex);
    np.cell_size = cell_frac * probe.radius();
    SphNeighbours nb(np);
    nb.build(ps, ex);
    EXPECT_DOUBLE_EQ(nb.radius(), 2.0 * h_max(ps) + skin);
    EXPECT_EQ(nb.reach(), cell_frac == 1.0 ? 1 : cell_frac == 0.0 ? 2 : 4);
    EXPECT_FALSE(nb.sparse());
    expect_equal_lists(nb, ps);
    EXPECT_GT(nb.num_entries(), 20 * ps.size());  // the test is not vacuous
  }
  // cell-sorted store
  SphNeighbours nb(NeighbourParams{2.0, skin, 0.0, 128});  // several chunks
  const auto perm = nb.sort_permutation(ps);
  PermutationScratch scratch;
  apply_permutation(ps, perm, scratch);
  nb.build(ps, ex);
  expect_equal_lists(nb, ps);
}

// A store sorted by cell and then moved a little: the search reads the positions through their
// copy in cell order (engine/sph_neighbours.cpp); the lists must equal brute force, in cell order.
TEST(SphNeighbours, NearlyCellOrderedStoreEqualsBruteForce) {
  Executor ex(2);
  ParticleStore ps = random_particles(3000, 4);
  const double skin = 0.1 * h_max(ps);
  SphNeighbours nb(NeighbourParams{2.0, skin, 0.0, 128});
  PermutationScratch scratch;
  apply_permutation(ps, nb.sort_permutation(ps), scratch);
  nb.build(ps, ex);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> move(-0.4 * nb.cell(), 0.4 * nb.cell());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps.x[i] += move(rng);
    ps.y[i] += move(rng);
    ps.z[i] += move(rng);
  }
  SphNeighbours probe(NeighbourParams{2.0, skin, 0.0, 128});  // (the span lives in probe)
  const auto perm = probe.sort_permutation(ps);
  std::size_t out_of_place = 0;
  for (std::size_t k = 0; k < perm.size(); ++k)
    out_of_place += perm[k] != static_cast<std::int32_t>(k) ? 1 : 0;
  EXPECT_GT(out_of_place, ps.size() / 10);  // the store is no longer in cell order
  nb.build(ps, ex);
  expect_equal_lists(nb, ps);
}

// The solver's case: a part filled on a lattice (x fastest, z slowest) and never sorted by cell,
// then moved a little. Its lists are not ascending (the cell order of a lattice-ordered store
// interleaves lattice planes and rows), and must still equal brute force, in cell order.
TEST(SphNeighbours, LatticeFillOrderEqualsBruteForce) {
  Executor ex(2);
  ParticleStore ps;
  LatticeFill f;
  f.dx = 0.002;
  f.density = 1000.0;
  f.origin = {0.0003, -0.0002, 0.0001};
  fill_box(ps, f, {0.0, 0.0, 0.0}, {0.03, 0.024, 0.02});
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> move(-0.2 * f.dx, 0.2 * f.dx);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps.x[i] += move(rng);
    ps.y[i] += move(rng);
    ps.z[i] += move(rng);
  }
  SphNeighbours nb(NeighbourParams{2.0, 0.2 * ps.h[0], 0.0, 128});
  nb.build(ps, ex);
  std::size_t descents = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto l = nb.neighbours(i);
    for (std::size_t k = 1; k < l.size(); ++k) descents += l[k - 1] > l[k] ? 1 : 0;
  }
  EXPECT_GT(descents, ps.size());  // the lists are not in index order: the test is not vacuous
  expect_equal_lists(nb, ps);
}

TEST(SphNeighbours, FarApartParticlesUseTheSparseGrid) {
  Executor ex(1);
  ParticleStore ps = random_particles(1500, 2);
  // a third of them 100 m away: a dense grid would need ~1e13 cells
  for (std::size_t i = 0; i < ps.size(); i += 3) {
    ps.x[i] += 100.0;
    ps.z[i] -= 40.0;
  }
  SphNeighbours nb(NeighbourParams{2.0, 1e-4, 0.0, 100});
  nb.build(ps, ex);
  EXPECT_TRUE(nb.sparse());
  expect_equal_lists(nb, ps);
}

TEST(SphNeighbours, SerialEqualsTwoThreadsBitwise) {
  Executor ex1(1), ex2(2);
  ParticleStore ps = random_particles(8000, 3);
  const NeighbourParams np{2.0, 0.1 * h_max(ps), 0.0, 64};  // 125 chunks
  for (const bool sorted : {false, true}) {
    if (sorted) {
      PermutationScratch scratch;
      SphNeighbours s(np);
      apply_permutation(ps, s.sort_permutation(ps), scratch);
    }
    SphNeighbours a(np), b(np);
    a.build(ps, ex1);
    b.build(ps, ex2);
    EXPECT_EQ(a.ptr(), b.ptr());
    EXPECT_TRUE(a.idx() == b.idx());
    EXPECT_GT(a.num_entries(), 50 * ps.size());
    // a rebuild on the same object (buffers reused) gives the same lists
    b.build(ps, ex2);
    EXPECT_TRUE(a.idx() == b.idx());
    EXPECT_EQ(b.builds(), 2);
  }
}

TEST(SphNeighbours, SortPermutationIsByCellThenIndex) {
  Executor ex(1);
  ParticleStore ps = random_particles(2000, 4);
  SphNeighbours nb(NeighbourParams{2.0, 1e-4});
  nb.build(ps, ex);
  // the lists as sets of ext ids, to compare across the permutation
  std::map<std::int64_t, std::vector<std::int64_t>> before;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    auto& v = before[ps.ext_id[i]];
    for (const std::int32_t j : nb.neighbours(i)) v.push_back(ps.ext_id[j]);
    std::sort(v.begin(), v.end());
  }
  const auto span = nb.sort_permutation(ps);
  const std::vector<std::int32_t> perm(span.begin(), span.end());
  // keys of the permuted order are non-decreasing, ties in increasing original index
  const double inv = 1.0 / nb.cell();
  double lo[3] = {ps.x[0], ps.y[0], ps.z[0]};
  for (std::size_t i = 0; i < ps.size(); ++i) {
    lo[0] = std::min(lo[0], ps.x[i]);
    lo[1] = std::min(lo[1], ps.y[i]);
    lo[2] = std::min(lo[2], ps.z[i]);
  }
  const auto d = nb.dims();
  auto key = [&](std::int32_t i) {
    const auto c = [&](double v, double l, std::int64_t n) {
      return std::min(static_cast<std::int64_t>((v - l) * inv), n - 1);
    };
    return c(ps.x[i], lo[0], d[0]) +
           d[0] * (c(ps.y[i], lo[1], d[1]) + d[1] * c(ps.z[i], lo[2], d[2]));
  };
  for (std::size_t k = 1; k < perm.size(); ++k) {
    const auto k0 = key(perm[k - 1]), k1 = key(perm[k]);
    ASSERT_TRUE(k0 < k1 || (k0 == k1 && perm[k - 1] < perm[k])) << k;
  }
  const ParticleStore old = ps;
  PermutationScratch scratch;
  apply_permutation(ps, perm, scratch);
  for (std::size_t k = 0; k < ps.size(); ++k) {  // every array moved together
    const auto o = static_cast<std::size_t>(perm[k]);
    ASSERT_EQ(ps.x[k], old.x[o]);
    ASSERT_EQ(ps.h[k], old.h[o]);
    ASSERT_EQ(ps.mass[k], old.mass[o]);
    ASSERT_EQ(ps.ext_id[k], old.ext_id[o]);
  }
  // sorted now: the permutation is the identity, the lists are the same sets
  const auto again = nb.sort_permutation(ps);
  for (std::size_t k = 0; k < again.size(); ++k) ASSERT_EQ(again[k], static_cast<std::int32_t>(k));
  nb.build(ps, ex);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    std::vector<std::int64_t> v;
    for (const std::int32_t j : nb.neighbours(i)) v.push_back(ps.ext_id[j]);
    std::sort(v.begin(), v.end());
    ASSERT_EQ(v, before[ps.ext_id[i]]);
  }
  // a bad permutation is refused before anything moves
  std::vector<std::int32_t> bad = perm;
  bad[3] = bad[4];
  EXPECT_THROW(apply_permutation(ps, bad, scratch), std::invalid_argument);
  EXPECT_EQ(ps.x[3], old.x[static_cast<std::size_t>(perm[3])]);
}

TEST(SphNeighbours, RebuildExactlyWhenDisplacementPassesHalfTheSkin) {
  Executor ex(1);
  // exact binary values: h = 1, skin = 0.25 (skin/2 = 0.125)
  ParticleStore ps;
  ps.resize(27);
  for (std::size_t i = 0; i < 27; ++i) {
    ps.x[i] = 1.0 + static_cast<double>(i % 3);
    ps.y[i] = 1.0 + static_cast<double>((i / 3) % 3);
    ps.z[i] = 1.0 + static_cast<double>(i / 9);
    ps.h[i] = 1.0;
  }
  SphNeighbours nb(NeighbourParams{2.0, 0.25});
  EXPECT_TRUE(nb.needs_rebuild(ps));  // never built
  nb.build(ps, ex);
  EXPECT_FALSE(nb.needs_rebuild(ps));
  ps.x[13] = 1.125 + 1.0;  // particle 13 is at (2, 2, 2): moved by exactly skin/2
  EXPECT_EQ(nb.max_displacement(ps), 0.125);
  EXPECT_FALSE(nb.needs_rebuild(ps));
  ps.x[13] = std::nextafter(2.125, 3.0);  // one ulp more
  EXPECT_TRUE(nb.needs_rebuild(ps));
  // displacement counts from the last build, not from the last check
  ps.x[13] = 2.0;
  ps.y[5] += 0.1;
  EXPECT_FALSE(nb.needs_rebuild(ps));
  ps.y[5] += 0.1;
  EXPECT_TRUE(nb.needs_rebuild(ps));
  nb.build(ps, ex);
  EXPECT_FALSE(nb.needs_rebuild(ps));
  // a growing h uses up the skin too: 2 * 0.0625 = skin / 2, and 0.0625 displacement
  ps.h[0] = 1.0625;
  ps.z[7] += 0.0625;
  EXPECT_FALSE(nb.needs_rebuild(ps));
  ps.z[7] += 0.0625;
  EXPECT_TRUE(nb.needs_rebuild(ps));
  nb.build(ps, ex);
  ps.x[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(nb.needs_rebuild(ps));
  ps.x[2] = 3.0;
  ps.resize(28);
  EXPECT_TRUE(nb.needs_rebuild(ps));
}

TEST(SphNeighbours, ListsStayCompleteUntilTheCriterionTriggers) {
  // the property the criterion protects: while needs_rebuild() is false, every pair within the
  // support now is in the lists of the last build
  Executor ex(1);
  ParticleStore ps = random_particles(2000, 6);
  const double skin = 0.2 * h_max(ps);
  SphNeighbours nb(NeighbourParams{2.0, skin});
  nb.build(ps, ex);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> step(0.0, 0.02 * skin);
  int checked = 0;
  for (int it = 0; it < 100 && !nb.needs_rebuild(ps); ++it, ++checked) {
    for (std::size_t i = 0; i < ps.size(); ++i) {
      ps.x[i] += step(rng);
      ps.y[i] += step(rng);
      ps.z[i] += step(rng);
    }
    if (nb.needs_rebuild(ps)) break;
    const double support = 2.0 * h_max(ps);
    const auto now = brute_force(ps, support);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const auto l = nb.neighbours(i);
      for (const std::int32_t j : now[i])  // (the lists are in cell order, not ascending)
        ASSERT_TRUE(std::find(l.begin(), l.end(), j) != l.end()) << i << " " << j << " it " << it;
    }
  }
  EXPECT_GT(checked, 3);
  EXPECT_TRUE(nb.needs_rebuild(ps) || checked == 100);
}

TEST(SphNeighbours, EmptyStore) {
  Executor ex(2);
  ParticleStore ps;
  SphNeighbours nb;
  EXPECT_TRUE(nb.sort_permutation(ps).empty());
  nb.build(ps, ex);
  EXPECT_EQ(nb.size(), 0u);
  EXPECT_EQ(nb.ptr(), std::vector<std::int32_t>{0});
  EXPECT_EQ(nb.num_entries(), 0u);
  EXPECT_FALSE(nb.needs_rebuild(ps));
  ps.resize(1);  // a single particle has no neighbour
  ps.h[0] = 1e-3;
  EXPECT_TRUE(nb.needs_rebuild(ps));
  nb.build(ps, ex);
  EXPECT_EQ(nb.neighbours(0).size(), 0u);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SphNeighbours, BadPositionsNameTheParticle) {
  Executor ex(1);
  ParticleStore ps = random_particles(500, 7);
  SphNeighbours nb(NeighbourParams{2.0, 1e-4});
  ps.y[37] = std::numeric_limits<double>::quiet_NaN();
  std::string msg = message_of([&] { nb.build(ps, ex); });
  EXPECT_NE(msg.find("particle 37 (id 1037)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("non-finite position"), std::string::npos) << msg;
  EXPECT_THROW(nb.sort_permutation(ps), std::runtime_error);
  ps.y[37] = 0.0;
  ps.z[412] = std::numeric_limits<double>::infinity();
  msg = message_of([&] { nb.build(ps, ex); });
  EXPECT_NE(msg.find("particle 412"), std::string::npos) << msg;
  ps.z[412] = 0.0;
  ps.x[99] = 1e7;  // 10 000 km away: more than 2^20 cells
  msg = message_of([&] { nb.build(ps, ex); });
  EXPECT_NE(msg.find("particle 99"), std::string::npos) << msg;
  EXPECT_NE(msg.find("left the model"), std::string::npos) << msg;
  ps.x[99] = 0.0;
  ps.h[250] = 0.0;
  msg = message_of([&] { nb.build(ps, ex); });
  EXPECT_NE(msg.find("particle 250"), std::string::npos) << msg;
  ps.h[250] = 1e-3;
  EXPECT_NO_THROW(nb.build(ps, ex));
  EXPECT_THROW(SphNeighbours(NeighbourParams{2.0, -1.0}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// lattice fills

LatticeFill fill_spec(double dx, double density = 1000.0) {
  LatticeFill f;
  f.dx = dx;
  f.density = density;
  return f;
}

// lattice indices i with o + (i + 1/2) dx in [lo, hi)
std::int64_t axis_count(double o, double dx, double lo, double hi) {
  std::int64_t n = 0;
  for (std::int64_t i = -10000; i <= 10000; ++i) {
    const double x = o + (static_cast<double>(i) + 0.5) * dx;
    if (x >= lo && x < hi) ++n;
  }
  return n;
}

TEST(SphFill, BoxCountMassAndIds) {
  ParticleStore ps;
  LatticeFill f = fill_spec(0.005, 1100.0);
  EXPECT_EQ(fill_box(ps, f, {0.0, 0.0, 0.0}, {0.1, 0.05, 0.02}), 20u * 10u * 4u);
  ASSERT_EQ(ps.size(), 800u);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ASSERT_DOUBLE_EQ(ps.mass[i], 1100.0 * 0.005 * 0.005 * 0.005);
    ASSERT_EQ(ps.h[i], 1.2 * 0.005);
    ASSERT_EQ(ps.rho[i], 1100.0);
    ASSERT_EQ(ps.rho0[i], 1100.0);
    ASSERT_EQ(ps.ext_id[i], static_cast<std::int64_t>(i) + 1);
  }
  double mass = 0.0;
  for (const double m : ps.mass) mass += m;
  EXPECT_NEAR(mass, 1100.0 * 0.1 * 0.05 * 0.02, 1e-12);
  EXPECT_EQ(ps.x[0], 0.0025);
  EXPECT_EQ(ps.x[1], 0.0075);  // x fastest
  // a box not aligned with the lattice, appended after the first: ids continue
  f.origin = {0.0011, -0.0007, 0.0003};
  f.h_factor = 1.5;
  f.material = 3;
  const std::array<double, 3> lo{0.0123, -0.0131, 0.2}, hi{0.0517, 0.0066, 0.2213};
  const std::size_t n = fill_box(ps, f, lo, hi);
  std::int64_t expect = 1;
  for (int a = 0; a < 3; ++a)
    expect *= axis_count(f.origin[static_cast<std::size_t>(a)], f.dx,
                         lo[static_cast<std::size_t>(a)], hi[static_cast<std::size_t>(a)]);
  EXPECT_EQ(static_cast<std::int64_t>(n), expect);
  EXPECT_EQ(ps.size(), 800u + n);
  EXPECT_EQ(ps.ext_id[800], 801);
  EXPECT_EQ(ps.material[800], 3);
  EXPECT_EQ(ps.h[800], 1.5 * 0.005);
  EXPECT_THROW(fill_box(ps, fill_spec(0.0), lo, hi), std::invalid_argument);
  EXPECT_THROW(fill_box(ps, fill_spec(1e-9), {0, 0, 0}, {1, 1, 1}), std::invalid_argument);
}

TEST(SphFill, EllipsoidVolume) {
  ParticleStore ps;
  const double dx = 0.002, a = 0.05, b = 0.03, c = 0.02;
  const std::size_t n = fill_ellipsoid(ps, fill_spec(dx), {0.01, -0.02, 0.3}, {a, b, c});
  const double expect = 4.0 / 3.0 * std::numbers::pi * a * b * c / (dx * dx * dx);  // 15 708
  EXPECT_NEAR(static_cast<double>(n) / expect, 1.0, 0.02) << n << " vs " << expect;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = (ps.x[i] - 0.01) / a, v = (ps.y[i] + 0.02) / b, w = (ps.z[i] - 0.3) / c;
    ASSERT_LT(u * u + v * v + w * w, 1.0);
  }
}

TEST(SphFill, CubeSurfaceMinusInnerBoxes) {
  ParticleStore ps;
  const double dx = 0.005, rho = 1050.0;
  const ClosedSurface outer = box_surface({0.0, 0.0, 0.0}, {0.1, 0.1, 0.1}, "outer");
  const std::vector<ClosedSurface> holes = {
      box_surface({0.03, 0.03, 0.03}, {0.07, 0.07, 0.07}, "organ a"),
      box_surface({0.075, 0.01, 0.0}, {0.095, 0.03, 0.02}, "organ b")};
  EXPECT_NEAR(enclosed_volume(outer), 1e-3, 1e-15);
  const std::size_t n = fill_surface(ps, fill_spec(dx, rho), outer, holes);
  EXPECT_EQ(n, 20u * 20u * 20u - 8u * 8u * 8u - 4u * 4u * 4u);  // 7424
  double mass = 0.0;
  for (const double m : ps.mass) mass += m;
  const double volume = 1e-3 - 0.04 * 0.04 * 0.04 - 0.02 * 0.02 * 0.02;
  EXPECT_NEAR(mass, rho * volume, 1e-11 * rho * volume);
  // the same region by boxes: the same particles
  ParticleStore by_box;
  fill_box(by_box, fill_spec(dx, rho), {0.0, 0.0, 0.0}, {0.1, 0.1, 0.1});
  std::size_t kept = 0;
  for (std::size_t i = 0; i < by_box.size(); ++i) {
    const double x = by_box.x[i], y = by_box.y[i], z = by_box.z[i];
    const bool in_a = x > 0.03 && x < 0.07 && y > 0.03 && y < 0.07 && z > 0.03 && z < 0.07;
    const bool in_b = x > 0.075 && x < 0.095 && y > 0.01 && y < 0.03 && z > 0.0 && z < 0.02;
    if (in_a || in_b) continue;
    ASSERT_LT(kept, ps.size());
    ASSERT_EQ(ps.x[kept], x);
    ASSERT_EQ(ps.y[kept], y);
    ASSERT_EQ(ps.z[kept], z);
    ++kept;
  }
  EXPECT_EQ(kept, n);
}

TEST(SphFill, SurfaceThroughLatticePoints) {
  // faces, edges and quad diagonals through lattice points: the fixed positive offset of the
  // query point puts the points of the -x, -y, -z faces inside and those of the +x, +y, +z faces
  // outside, i.e. the half-open box
  const double dx = 1.0 / 256.0;  // a power of 2: the lattice coordinates are exact
  auto at = [&](int i) { return (i + 0.5) * dx; };
  ParticleStore s, b;
  const std::array<double, 3> lo{at(0), at(2), at(-3)}, hi{at(10), at(8), at(2)};
  const std::size_t n = fill_surface(s, fill_spec(dx), box_surface(lo, hi));
  EXPECT_EQ(n, 10u * 6u * 5u);
  fill_box(b, fill_spec(dx), lo, hi);
  ASSERT_EQ(s.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(s.x[i], b.x[i]);
    ASSERT_EQ(s.y[i], b.y[i]);
    ASSERT_EQ(s.z[i], b.z[i]);
  }
}

std::array<double, 3> rotate(const std::array<double, 3>& p) {
  // rotation by 30 degrees about z, then 20 degrees about x
  const double c1 = std::cos(0.5235987755982988), s1 = std::sin(0.5235987755982988);
  const double c2 = std::cos(0.3490658503988659), s2 = std::sin(0.3490658503988659);
  const double x = c1 * p[0] - s1 * p[1], y = s1 * p[0] + c1 * p[1], z = p[2];
  return {x, c2 * y - s2 * z, s2 * y + c2 * z};
}
std::array<double, 3> unrotate(const std::array<double, 3>& p) {
  const double c1 = std::cos(0.5235987755982988), s1 = std::sin(0.5235987755982988);
  const double c2 = std::cos(0.3490658503988659), s2 = std::sin(0.3490658503988659);
  const double y = c2 * p[1] + s2 * p[2], z = -s2 * p[1] + c2 * p[2], x = p[0];
  return {c1 * x + s1 * y, -s1 * x + c1 * y, z};
}

TEST(SphFill, RotatedCubeMatchesTheAnalyticInsideTest) {
  const double dx = 0.004, half = 0.05;
  ClosedSurface cube = box_surface({-half, -half, -half}, {half, half, half}, "rotated");
  for (auto& p : cube.nodes) p = rotate(p);
  EXPECT_NEAR(enclosed_volume(cube), 8 * half * half * half, 1e-15);
  ParticleStore ps;
  const std::size_t n = fill_surface(ps, fill_spec(dx), cube);
  // every lattice point in the bounding sphere, tested in the cube's frame
  std::size_t expect = 0;
  for (int k = -25; k < 25; ++k)  // +-0.1 m, beyond the circumscribed sphere (0.087 m)
    for (int j = -25; j < 25; ++j)
      for (int i = -25; i < 25; ++i) {
        const auto u = unrotate({(i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx});
        if (std::abs(u[0]) < half && std::abs(u[1]) < half && std::abs(u[2]) < half) ++expect;
      }
  EXPECT_EQ(n, expect);
  EXPECT_NEAR(static_cast<double>(n) * dx * dx * dx / (8 * half * half * half), 1.0, 0.02);
  for (std::size_t i = 0; i < n; ++i) {
    const auto u = unrotate({ps.x[i], ps.y[i], ps.z[i]});
    ASSERT_LT(std::max({std::abs(u[0]), std::abs(u[1]), std::abs(u[2])}), half);
  }
}

TEST(SphFill, TriangulatedOctahedron) {
  // |x| + |y| + |z| < r as 8 triangles (quads with the last index repeated)
  const double r = 0.0437, dx = 0.002;  // r/dx irrational-ish: no lattice point on a face
  ClosedSurface oct;
  oct.name = "octahedron";
  oct.nodes = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  for (const int sx : {0, 1})
    for (const int sy : {2, 3})
      for (const int sz : {4, 5}) {
        // outward: (x, y, z) counter-clockwise seen from outside when the octant sign is +
        const bool flip = ((sx == 1) + (sy == 3) + (sz == 5)) % 2 == 1;
        oct.faces.push_back(flip ? std::array<std::int32_t, 4>{sx, sz, sy, sy}
                                 : std::array<std::int32_t, 4>{sx, sy, sz, sz});
      }
  EXPECT_NEAR(enclosed_volume(oct), 4.0 / 3.0 * r * r * r, 1e-15);
  ParticleStore ps;
  const std::size_t n = fill_surface(ps, fill_spec(dx), oct);
  std::size_t expect = 0;
  for (int k = -30; k < 30; ++k)
    for (int j = -30; j < 30; ++j)
      for (int i = -30; i < 30; ++i)
        if (std::abs((i + 0.5) * dx) + std::abs((j + 0.5) * dx) + std::abs((k + 0.5) * dx) < r)
          ++expect;
  EXPECT_EQ(n, expect);
}

// A sphere of radius r as a closed quad surface: the 6 faces of a cube, m x m quads each,
// projected onto the sphere (nodes shared between faces).
ClosedSurface quad_sphere(double r, int m) {
  ClosedSurface s;
  s.name = "sphere";
  std::map<std::tuple<int, int, int>, std::int32_t> id;
  auto node = [&](int i, int j, int k) {
    const auto key = std::make_tuple(i, j, k);
    const auto it = id.find(key);
    if (it != id.end()) return it->second;
    const double p[3] = {-1.0 + 2.0 * i / m, -1.0 + 2.0 * j / m, -1.0 + 2.0 * k / m};
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    s.nodes.push_back({r * p[0] / l, r * p[1] / l, r * p[2] / l});
    return id[key] = static_cast<std::int32_t>(s.nodes.size() - 1);
  };
  for (int a = 0; a < 3; ++a)
    for (const int side : {0, m})
      for (int u = 0; u < m; ++u)
        for (int v = 0; v < m; ++v) {
          // (a, b, c) cyclic: e_b x e_c = e_a, outward on the side m
          auto at = [&](int du, int dv) {
            int c[3];
            c[a] = side;
            c[(a + 1) % 3] = u + du;
            c[(a + 2) % 3] = v + dv;
            return node(c[0], c[1], c[2]);
          };
          const std::array<std::int32_t, 4> q{at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
          s.faces.push_back(side == m ? q : std::array<std::int32_t, 4>{q[0], q[3], q[2], q[1]});
        }
  return s;
}

TEST(SphFill, QuadSphereMatchesItsVolume) {
  const double r = 0.04, dx = 0.002;
  const ClosedSurface sphere = quad_sphere(r, 12);
  const double v = enclosed_volume(sphere);
  EXPECT_NEAR(v / (4.0 / 3.0 * std::numbers::pi * r * r * r), 1.0, 0.02);  // inscribed polyhedron
  ParticleStore ps;
  const std::size_t n = fill_surface(ps, fill_spec(dx), sphere);
  EXPECT_NEAR(static_cast<double>(n) * dx * dx * dx / v, 1.0, 0.01);
  // the points are inside the sphere, and nothing deeper than a spacing inside is missed
  ParticleStore ball;
  fill_ellipsoid(ball, fill_spec(dx), {0, 0, 0}, {r - 0.05 * r, r - 0.05 * r, r - 0.05 * r});
  std::size_t deep = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::sqrt(ps.x[i] * ps.x[i] + ps.y[i] * ps.y[i] + ps.z[i] * ps.z[i]);
    ASSERT_LT(d, r);
    if (d < 0.95 * r) ++deep;
  }
  EXPECT_EQ(deep, ball.size());
  EXPECT_TRUE(point_inside(sphere, {0.0, 0.0, 0.0}, dx));
  EXPECT_TRUE(point_inside(sphere, {0.9 * r, 0.0, 0.0}, dx));
  EXPECT_FALSE(point_inside(sphere, {1.01 * r, 0.0, 0.0}, dx));
  EXPECT_FALSE(point_inside(sphere, {0.6 * r, 0.6 * r, 0.6 * r}, dx));  // |p| = 1.04 r
}

TEST(SphFill, BadSurfacesAreRefused) {
  ParticleStore ps;
  const LatticeFill f = fill_spec(0.005);
  ClosedSurface open = box_surface({0, 0, 0}, {0.1, 0.1, 0.1}, "open box");
  open.faces.pop_back();  // the +x face
  const auto msg = [&](const ClosedSurface& s) {
    try {
      fill_surface(ps, f, s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg(open).find("'open box'"), std::string::npos) << msg(open);
  ClosedSurface inward = box_surface({0, 0, 0}, {0.1, 0.1, 0.1}, "inward");
  for (auto& q : inward.faces) std::swap(q[1], q[3]);
  EXPECT_NE(msg(inward).find("outward"), std::string::npos) << msg(inward);
  ClosedSurface bad_index = box_surface({0, 0, 0}, {0.1, 0.1, 0.1}, "bad index");
  bad_index.faces[2][1] = 8;
  EXPECT_NE(msg(bad_index).find("node 8"), std::string::npos) << msg(bad_index);
  EXPECT_EQ(ps.size(), 0u);  // nothing partial
}

}  // namespace
}  // namespace blunt
