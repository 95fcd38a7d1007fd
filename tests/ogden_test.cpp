// Symmetric 3x3 eigenvalues, isotropic matrix functions and the Ogden stress kernel (issue 3
// groundwork), against Eigen's eigen-decomposition and the closed-form uniaxial response.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "engine/simd.hpp"
#include "kernels/eigen_sym3.hpp"
#include "kernels/materials/ogden.hpp"

namespace blunt {
namespace {

Eigen::Matrix3d to_eigen(const Sym6<double>& s) {
  Eigen::Matrix3d m;
  m << s.xx, s.xy, s.zx, s.xy, s.yy, s.yz, s.zx, s.yz, s.zz;
  return m;
}

Mat3<double> to_mat(const Eigen::Matrix3d& m) {
  Mat3<double> f;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f.a[i][j] = m(i, j);
  return f;
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

// A two-term Ogden rubber (the form of the SEBS gel of Table 2: alpha 2 and -2) and a
// three-term one with non-integer exponents.
OgdenParams gel() {
  OgdenParams p;
  p.density = 1000.0;
  p.terms = 2;
  p.mu[0] = 6e3;
  p.alpha[0] = 2.0;
  p.mu[1] = -2e3;
  p.alpha[1] = -2.0;
  p.bulk = 5e6;
  return p;
}
OgdenParams rubber3() {
  OgdenParams p;
  p.density = 1100.0;
  p.terms = 3;
  p.mu[0] = 0.63e6;
  p.alpha[0] = 1.3;
  p.mu[1] = 0.0012e6;
  p.alpha[1] = 5.0;
  p.mu[2] = -0.01e6;
  p.alpha[2] = -2.0;
  p.bulk = 200e6;
  return p;
}

// Reference: sigma from Eigen's eigenvectors of B.
Eigen::Matrix3d reference_stress(const OgdenParams& p, const Eigen::Matrix3d& f) {
  const Eigen::Matrix3d b = f * f.transpose();
  const double j = f.determinant();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b);
  Eigen::Vector3d lam = es.eigenvalues().cwiseSqrt();
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  for (int k = 0; k < p.terms; ++k) {
    Eigen::Vector3d lb;
    for (int i = 0; i < 3; ++i) lb[i] = std::pow(std::pow(j, -1.0 / 3.0) * lam[i], p.alpha[k]);
    const double mean = lb.sum() / 3.0;
    for (int i = 0; i < 3; ++i) tau[i] += p.mu[k] * (lb[i] - mean);
  }
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i)
    s += (tau[i] / j) * es.eigenvectors().col(i) * es.eigenvectors().col(i).transpose();
  return s + p.bulk * (j - 1.0) * Eigen::Matrix3d::Identity();
}

double max_abs_diff(const Sym6<double>& s, const Eigen::Matrix3d& r) {
  return (to_eigen(s) - r).cwiseAbs().maxCoeff();
}

TEST(EigenSym3, MatchesEigenIncludingRepeatedValues) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto check = [](const Eigen::Matrix3d& a) {
    const Sym6<double> s{a(0, 0), a(1, 1), a(2, 2), a(0, 1), a(1, 2), a(2, 0)};
    double e0, e1, e2;
    sym3_eigenvalues(s, e0, e1, e2);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(a);
    const double scale = a.norm();
    EXPECT_NEAR(e0, es.eigenvalues()[0], 1e-7 * scale);
    EXPECT_NEAR(e1, es.eigenvalues()[1], 1e-7 * scale);
    EXPECT_NEAR(e2, es.eigenvalues()[2], 1e-7 * scale);
    EXPECT_LE(e0, e1);
    EXPECT_LE(e1, e2);
  };
  for (int i = 0; i < 50; ++i) {
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = u(rng);
    check(m + m.transpose());
  }
  for (Eigen::Vector3d d :
       {Eigen::Vector3d(2, 2, 2), Eigen::Vector3d(1, 3, 3), Eigen::Vector3d(1, 1 + 1e-9, 2),
        Eigen::Vector3d(0.5, 0.5, 0.5 + 1e-12)}) {
    const Eigen::Matrix3d q = random_rotation(rng);
    check(q * d.asDiagonal() * q.transpose());
  }
  // an isotropic tensor gives exactly its value three times
  double e0, e1, e2;
  sym3_eigenvalues(Sym6<double>{3, 3, 3, 0, 0, 0}, e0, e1, e2);
  EXPECT_EQ(e0, 3.0);
  EXPECT_EQ(e2, 3.0);
}

TEST(Ogden, RandomDeformationsMatchEigenDecomposition) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (const OgdenParams& p : {gel(), rubber3()}) {
    for (int i = 0; i < 100; ++i) {
      Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) f(r, c) += u(rng);
      if (f.determinant() < 0.2) continue;
      const Eigen::Matrix3d ref = reference_stress(p, f);
      const Sym6<double> s = ogden_cauchy_stress(p, to_mat(f));
      EXPECT_LE(max_abs_diff(s, ref), 1e-9 * ref.cwiseAbs().maxCoeff() + 1e-9) << "case " << i;
    }
  }
}

// Equal and nearly equal stretches: the kernel stays accurate where eigenvectors do not exist.
TEST(Ogden, EqualAndNearlyEqualStretches) {
  std::mt19937_64 rng(3);
  for (const OgdenParams& p : {gel(), rubber3()}) {
    for (double delta : {1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-13, 0.0}) {
      for (const Eigen::Vector3d& base :
           {Eigen::Vector3d(1.3, 1.3, 0.7), Eigen::Vector3d(0.8, 0.8, 0.8),
            Eigen::Vector3d(1.6, 0.9, 0.9)}) {
        Eigen::Vector3d lam = base;
        lam[1] *= 1.0 + delta;
        if (base[0] == base[2]) lam[2] *= 1.0 - delta;  // three nearly equal
        const Eigen::Matrix3d q = random_rotation(rng);
        const Eigen::Matrix3d f = q * lam.asDiagonal() * q.transpose();
        // exact reference: the principal stresses of the known stretches, rotated back
        const double j = lam.prod();
        Eigen::Vector3d tau = Eigen::Vector3d::Zero();
        for (int k = 0; k < p.terms; ++k) {
          Eigen::Vector3d lb;
          for (int i = 0; i < 3; ++i)
            lb[i] = std::pow(std::pow(j, -1.0 / 3.0) * lam[i], p.alpha[k]);
          for (int i = 0; i < 3; ++i) tau[i] += p.mu[k] * (lb[i] - lb.sum() / 3.0);
        }
        const Eigen::Vector3d sig = tau / j + Eigen::Vector3d::Constant(p.bulk * (j - 1.0));
        const Eigen::Matrix3d ref = q * sig.asDiagonal() * q.transpose();
        const Sym6<double> s = ogden_cauchy_stress(p, to_mat(f));
        const double scale = ref.cwiseAbs().maxCoeff() + p.shear_modulus() * 1e-6;
        EXPECT_LE(max_abs_diff(s, ref), 1e-12 * scale)
            << "delta " << delta << " base " << base.transpose();
      }
    }
  }
}

// Uniaxial stretch of the incompressible material (J = 1): sigma_1 - sigma_2 =
// sum mu_k (lambda^a_k - lambda^(-a_k/2)) (verification.md), for stretches 0.5 to 2.
TEST(Ogden, UniaxialClosedForm) {
  for (const OgdenParams& p : {gel(), rubber3()}) {
    for (double lam = 0.5; lam <= 2.0001; lam += 0.05) {
      Mat3<double> f{};
      f.a[0][0] = lam;
      f.a[1][1] = f.a[2][2] = 1.0 / std::sqrt(lam);
      const Sym6<double> s = ogden_cauchy_stress(p, f);
      double exact = 0.0;
      for (int k = 0; k < p.terms; ++k)
        exact += p.mu[k] * (std::pow(lam, p.alpha[k]) - std::pow(lam, -0.5 * p.alpha[k]));
      EXPECT_NEAR(s.xx - s.yy, exact, 1e-10 * std::abs(exact) + 1e-6) << "lambda " << lam;
      EXPECT_NEAR(s.yy, s.zz, 1e-9 * std::abs(exact) + 1e-6);
      EXPECT_NEAR(s.xy, 0.0, 1e-9 * std::abs(exact) + 1e-6);
    }
  }
  // small-strain shear modulus mu0 = 1/2 sum mu_k alpha_k: simple shear gamma gives tau = mu0 gamma
  const OgdenParams p = rubber3();
  Mat3<double> f{};
  f.a[0][0] = f.a[1][1] = f.a[2][2] = 1.0;
  f.a[0][1] = 1e-6;
  EXPECT_NEAR(ogden_cauchy_stress(p, f).xy / 1e-6, p.shear_modulus(), 1e-5 * p.shear_modulus());
}

// Objectivity: sigma(Q F) = Q sigma(F) Q^T.
TEST(Ogden, ObjectiveUnderRotation) {
  std::mt19937_64 rng(4);
  const OgdenParams p = rubber3();
  Eigen::Matrix3d f;
  f << 1.2, 0.1, -0.05, 0.02, 0.9, 0.1, 0.0, -0.1, 1.05;
  const Eigen::Matrix3d s0 = to_eigen(ogden_cauchy_stress(p, to_mat(f)));
  for (int i = 0; i < 10; ++i) {
    const Eigen::Matrix3d q = random_rotation(rng);
    const Eigen::Matrix3d s1 = to_eigen(ogden_cauchy_stress(p, to_mat(Eigen::Matrix3d(q * f))));
    EXPECT_LE((s1 - q * s0 * q.transpose()).cwiseAbs().maxCoeff(), 1e-9 * s0.cwiseAbs().maxCoeff());
  }
}

// Scalar and SIMD lanes agree (relative 1e-12: pow, exp, acos and cos come from different
// libraries in the two paths).
TEST(Ogden, ScalarMatchesSimd) {
  using simd::Batch;
  constexpr std::size_t w = simd::kLanes;
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const OgdenParams p = rubber3();
  alignas(64) double fv[3][3][w];
  for (std::size_t l = 0; l < w; ++l)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        fv[i][j][l] = (i == j ? 1.0 : 0.0) + (l == 0 && i != j ? 0.0 : u(rng));
  Mat3<Batch> fb;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) fb.a[i][j] = simd::load_as<Batch>(fv[i][j]);
  const Sym6<Batch> sb = ogden_cauchy_stress(p, fb);
  alignas(64) double xx[w], xy[w];
  simd::store(xx, sb.xx);
  simd::store(xy, sb.xy);
  for (std::size_t l = 0; l < w; ++l) {
    Mat3<double> f;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) f.a[i][j] = fv[i][j][l];
    const Sym6<double> s = ogden_cauchy_stress(p, f);
    const double scale = std::abs(s.xx) + std::abs(s.xy) + 1.0;
    EXPECT_NEAR(xx[l], s.xx, 1e-11 * scale) << "lane " << l;
    EXPECT_NEAR(xy[l], s.xy, 1e-11 * scale) << "lane " << l;
  }
}

}  // namespace
}  // namespace blunt
