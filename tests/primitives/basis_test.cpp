#include "tandem/primitives/basis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Basis, FastExpMatchesStdExp) {
  std::mt19937_64 rng(7);  // fixed seed
  std::uniform_real_distribution<double> u(-700.0, 700.0);
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double x = i < 1000 ? -0.001 * i : u(rng);
    const double ref = std::exp(x);
    worst = std::max(worst, std::abs(fast_exp(x) - ref) / ref);
  }
  // Degree-13 Taylor on |r| <= ln2 / 2 truncates below 1e-17; rounding in the reduction and the
  // Horner steps adds a few ulp (2.2e-16 each): 1e-15 relative bounds it.
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(fast_exp(0.0), 1.0);
  EXPECT_GT(fast_exp(-1000.0), 0.0);  // clamped, not garbage
  EXPECT_LT(fast_exp(-1000.0), 1e-300);
  EXPECT_TRUE(std::isnan(fast_exp(std::nan(""))));
  // A NaN phase gives NaN activations (a diverged state stays visible), never a crash.
  const Basis basis = Basis::von_mises(25, 0.5);
  BasisActivation act(25);
  basis.evaluate(std::nan(""), act);
  EXPECT_TRUE(std::isnan(act.psi[0]));
  basis.evaluate(1e300, act);  // huge phases take the generic path
  EXPECT_NEAR(act.normalized.sum(), 1.0, 1e-12);
}

TEST(Basis, VonMisesMatchesDefinitionAtAnyPhase) {
  for (int kernels : {2, 5, 25, 60}) {
    for (double overlap : {0.1, 0.5, 0.9}) {
      const Basis basis = Basis::von_mises(kernels, overlap);
      BasisActivation act(kernels);
      for (double phase : {0.0, 0.3, kPi, 6.2, 2.0 * kPi, -1.1, 40.0}) {
        basis.evaluate(phase, act);
        double sum = 0.0;
        for (int i = 0; i < kernels; ++i) {
          const double c = 2.0 * kPi * i / kernels;
          const double ref = std::exp(basis.widths()[i] * (std::cos(phase - c) - 1.0));
          // Evaluated kernels: a few ulp of exp plus the argument's rounding, which is
          // h * 1e-16 for arguments up to 2h (h <= 1e4 here); dropped kernels are below e^-50.
          const double tol = 1e-14 * std::max(1.0, basis.widths()[i]) * ref + 2e-22;
          EXPECT_NEAR(act.psi[i], ref, tol)
              << kernels << " " << overlap << " " << phase << " " << i;
          sum += act.psi[i];
        }
        EXPECT_NEAR(act.sum, sum, 1e-15 * sum);
        EXPECT_NEAR(act.normalized.sum(), 1.0, 1e-14);
        // The support covers every nonzero kernel and support_normalized lists it in order.
        for (Eigen::Index j = 0; j < act.support_size; ++j) {
          const Eigen::Index i = (act.support_begin + j) % kernels;
          EXPECT_EQ(act.support_normalized[j], act.normalized[i]);
        }
        EXPECT_NEAR(act.support_normalized.head(act.support_size).sum(), 1.0, 1e-14);
      }
    }
  }
}

TEST(Basis, NeighboursCrossAtOverlap) {
  const Basis vm = Basis::von_mises(25, 0.5);
  BasisActivation act(25);
  const double mid = 0.5 * (vm.centres()[3] + vm.centres()[4]);
  vm.evaluate(mid, act);
  EXPECT_NEAR(act.psi[3], 0.5, 1e-13);
  EXPECT_NEAR(act.psi[4], 0.5, 1e-13);
  const Basis g = Basis::gaussian(10, 2.0, 0.3);
  BasisActivation ga(10);
  EXPECT_NEAR(g.centres()[0], 1.0, 1e-15);
  EXPECT_NEAR(g.centres()[9], std::exp(-2.0), 1e-15);
  g.evaluate(0.5 * (g.centres()[2] + g.centres()[3]), ga);
  EXPECT_NEAR(ga.psi[2], 0.3, 1e-13);
  const double x = 0.5 * (g.centres()[2] + g.centres()[3]);
  for (int i = 0; i < 10; ++i) {
    const double ref = std::exp(-g.widths()[i] * (x - g.centres()[i]) * (x - g.centres()[i]));
    // Relative rounding grows with the argument (up to ~500 here): 1e-13 relative; below
    // e^-708 fast_exp clamps (3e-308 instead of 0), hence the absolute 1e-300.
    EXPECT_NEAR(ga.psi[i], ref, 1e-13 * ref + 1e-300) << i;
  }
}

TEST(Basis, ActivationMatrixRowsEqualEvaluate) {
  const Basis basis = Basis::von_mises(12, 0.5);
  Eigen::VectorXd phases(4);
  phases << 0.0, 1.0, 3.0, 5.5;
  const Eigen::MatrixXd raw = basis.activation_matrix(phases, false);
  const Eigen::MatrixXd normalized = basis.activation_matrix(phases, true);
  BasisActivation act(12);
  for (int t = 0; t < 4; ++t) {
    basis.evaluate(phases[t], act);
    EXPECT_EQ(raw.row(t).transpose(), act.psi);
    EXPECT_EQ(normalized.row(t).transpose(), act.normalized);
  }
}

// Identical IEEE operations in the same order on both instruction sets: the activations must match
// bit for bit (not to a tolerance), which keeps runs byte-identical across CPUs.
TEST(Basis, SimdPathsGiveIdenticalBits) {
  if (!simd_path_supported(SimdPath::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937_64 rng(11);  // fixed seed
  std::uniform_real_distribution<double> u(-10.0, 20.0);
  // Widths from 9 (5 kernels, 0.9) to 1680 (60 kernels, 0.1): both sides of the clamp-free limit.
  for (int kernels : {5, 25, 60}) {
    for (double overlap : {0.1, 0.5, 0.9}) {
      Basis portable = Basis::von_mises(kernels, overlap);
      Basis avx2 = portable;
      portable.set_simd_path(SimdPath::kPortable);
      avx2.set_simd_path(SimdPath::kAvx2);
      EXPECT_EQ(portable.simd_path(), SimdPath::kPortable);
      EXPECT_EQ(avx2.simd_path(), SimdPath::kAvx2);
      BasisActivation a(kernels);
      BasisActivation b(kernels);
      for (int i = 0; i < 2000; ++i) {
        const double phase = i < 1000 ? 2.0 * kPi * i / 1000.0 : u(rng);
        portable.evaluate(phase, a);
        avx2.evaluate(phase, b);
        ASSERT_EQ(a.sum, b.sum) << kernels << " " << overlap << " " << phase;
        ASSERT_EQ(a.psi, b.psi) << kernels << " " << overlap << " " << phase;
        ASSERT_EQ(a.normalized, b.normalized) << kernels << " " << overlap << " " << phase;
        ASSERT_EQ(a.support_begin, b.support_begin);
        ASSERT_EQ(a.support_size, b.support_size);
      }
    }
  }
  // Gaussian kernels of the discrete phase: every kernel is evaluated.
  for (int kernels : {5, 25, 50}) {
    Basis portable = Basis::gaussian(kernels, 4.0, 0.5);
    Basis avx2 = portable;
    portable.set_simd_path(SimdPath::kPortable);
    avx2.set_simd_path(SimdPath::kAvx2);
    BasisActivation a(kernels);
    BasisActivation b(kernels);
    for (int i = 0; i <= 1000; ++i) {
      const double x = 1.2 * i / 1000.0;
      portable.evaluate(x, a);
      avx2.evaluate(x, b);
      ASSERT_EQ(a.sum, b.sum) << kernels << " " << x;
      ASSERT_EQ(a.psi, b.psi) << kernels << " " << x;
      ASSERT_EQ(a.normalized, b.normalized) << kernels << " " << x;
    }
  }
}

TEST(Basis, BadInputNamesWhatAndWhere) {
  try {
    Basis::von_mises(1, 0.5);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Basis::von_mises: kernels must be >= 2, got 1");
  }
  try {
    Basis::gaussian(5, 2.0, 1.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Basis::gaussian: overlap must be in (0, 1), got 1.000000");
  }
  try {
    Basis(Kernel::kGaussian, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(2));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Basis: widths must have one entry per centre (3), got 2");
  }
  try {
    parse_kernel("rbf", "dmp.json:/kernel");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "dmp.json:/kernel: kernel must be 'gaussian' or 'von_mises', got 'rbf'");
  }
  EXPECT_EQ(parse_kernel(kernel_name(Kernel::kVonMises), "x"), Kernel::kVonMises);
  EXPECT_EQ(parse_kernel(kernel_name(Kernel::kGaussian), "x"), Kernel::kGaussian);
}

}  // namespace
}  // namespace tandem
