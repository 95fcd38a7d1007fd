// Prony-series viscoelasticity (issue 3 groundwork): relaxation after a ramped step strain
// against the analytic hereditary integral, and the instantaneous and long-term limits.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/materials/prony.hpp"

namespace blunt {
namespace {

PronyParams gel_relaxation() {  // two terms, an arbitrary test set
  PronyParams p;
  p.terms = 2;
  p.g[0] = 0.5;
  p.tau[0] = 1e-3;
  p.g[1] = 0.2;
  p.tau[1] = 2e-2;
  return p;
}

// s_e ramps linearly from 0 to S over [0, t_r] and is then held; analytically, for t >= t_r,
// s(t) = S (g_inf + sum_i g_i (tau_i / t_r) (1 - e^(-t_r/tau_i)) e^(-(t - t_r)/tau_i)).
TEST(Prony, RelaxationAfterRampedStepMatchesAnalytic) {
  const PronyParams p = gel_relaxation();
  const Sym6<double> big{3e3, -1e3, -2e3, 5e2, 0.0, -4e2};
  const double t_ramp = 1e-4, dt = 1e-5;
  Sym6<double> h[2] = {{0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}};
  Sym6<double> s_old{0, 0, 0, 0, 0, 0}, s{};
  double t = 0.0;
  for (int n = 0; n < 30000; ++n) {  // 0.3 s = 15 tau_2
    t += dt;
    const double f = std::min(t / t_ramp, 1.0);
    const Sym6<double> s_new = f * big;
    s = prony_update(p, s_old, s_new, h, dt);
    s_old = s_new;
    if (t >= t_ramp) {
      double g = p.g_inf();
      for (int i = 0; i < p.terms; ++i)
        g += p.g[i] * (p.tau[i] / t_ramp) * (1.0 - std::exp(-t_ramp / p.tau[i])) *
             std::exp(-(t - t_ramp) / p.tau[i]);
      ASSERT_NEAR(s.xx, g * big.xx, 1e-9 * std::abs(big.xx)) << "t = " << t;
      ASSERT_NEAR(s.zx, g * big.zx, 1e-9 * std::abs(big.zx)) << "t = " << t;
    }
  }
  // long-term limit: g_inf of the elastic stress
  EXPECT_NEAR(s.xx, p.g_inf() * big.xx, 1e-6 * std::abs(big.xx));
}

// A fast step (dt << tau) gives the instantaneous response s = s_e (g(0) = 1).
TEST(Prony, InstantaneousResponseIsElastic) {
  const PronyParams p = gel_relaxation();
  Sym6<double> h[2] = {{0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}};
  const Sym6<double> zero{0, 0, 0, 0, 0, 0}, se{1e3, 0, -1e3, 2e2, 0, 0};
  const Sym6<double> s = prony_update(p, zero, se, h, 1e-12);
  EXPECT_NEAR(s.xx, se.xx, 1e-6);
  EXPECT_NEAR(s.xy, se.xy, 1e-6);
}

}  // namespace
}  // namespace blunt
