// Claims files and their verdicts: the three levels (holds, holds on the mean, fails) on
// constructed samples, Welch's interval of lhs - factor * rhs against a hand computation, single
// seeds and zero variance, variants, and file:line:col for bad input.
#include "tandem/tasks/claims.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

// t quantiles from the printed table (as in stats_test.cpp).
constexpr double kT975Dof2 = 4.302653;
constexpr double kT975Dof4 = 2.776445;
// The table's 7 digits: the interval ends below agree with it within 1e-5 (t's rounding error
// 5e-7 times at most 10 standard errors, plus the same on the mean).
constexpr double kTableTolerance = 1e-5;

Claim value_claim(ClaimOp op, double value) {
  Claim c;
  c.lhs = {"a", "m"};
  c.op = op;
  c.rhs_value = value;
  return c;
}

Claim metric_claim(ClaimOp op, double factor) {
  Claim c;
  c.lhs = {"a", "m"};
  c.op = op;
  c.rhs_metric = MetricRef{"b", "m"};
  c.factor = factor;
  return c;
}

MetricSamples samples(const std::vector<double>& a, const std::vector<double>& b = {}) {
  MetricSamples s{{MetricRef{"a", "m"}, a}};
  if (!b.empty()) s.push_back({MetricRef{"b", "m"}, b});
  return s;
}

// {1, 2, 3}: mean 2, s = 1, 95 % interval 2 -+ t(0.975, 2) / sqrt(3) = [-0.484138, 4.484138].
TEST(ClaimsTest, AValueClaimHasThreeLevelsByWhereTheIntervalIs) {
  const double half = kT975Dof2 / std::sqrt(3.0);
  const MetricSamples s = samples({1.0, 2.0, 3.0});

  const ClaimVerdict holds = check_claim(value_claim(ClaimOp::kLessEqual, 5.0), s);
  EXPECT_TRUE(holds.holds);
  EXPECT_EQ(holds.level, ClaimLevel::kHolds);
  EXPECT_EQ(holds.interval_kind, ClaimIntervalKind::kStudent);
  EXPECT_NEAR(holds.interval.low, 2.0 - half, kTableTolerance);
  EXPECT_NEAR(holds.interval.high, 2.0 + half, kTableTolerance);
  EXPECT_EQ(holds.interval_bound, 5.0);
  EXPECT_EQ(holds.dof, 2.0);
  EXPECT_EQ(holds.reason, "");

  // 4 is above the mean but inside the interval: not significant with three seeds.
  const ClaimVerdict mean_only = check_claim(value_claim(ClaimOp::kLessEqual, 4.0), s);
  EXPECT_TRUE(mean_only.holds);
  EXPECT_EQ(mean_only.level, ClaimLevel::kHoldsOnMean);
  EXPECT_EQ(mean_only.reason, "95 % interval [-0.484138, 4.48414] reaches over 4");

  const ClaimVerdict fails = check_claim(value_claim(ClaimOp::kLessEqual, 1.5), s);
  EXPECT_FALSE(fails.holds);
  EXPECT_EQ(fails.level, ClaimLevel::kFails);
  EXPECT_EQ(fails.reason, "mean 2, bound 1.5");

  // The other way round: > and >= look at the interval's low end.
  EXPECT_EQ(check_claim(value_claim(ClaimOp::kGreater, -1.0), s).level, ClaimLevel::kHolds);
  EXPECT_EQ(check_claim(value_claim(ClaimOp::kGreaterEqual, 0.0), s).level,
            ClaimLevel::kHoldsOnMean);
  EXPECT_EQ(check_claim(value_claim(ClaimOp::kGreater, 2.0), s).level, ClaimLevel::kFails);
  EXPECT_EQ(check_claim(value_claim(ClaimOp::kLess, 4.5), s).level, ClaimLevel::kHolds);
}

// Zero variance over several seeds: the interval is the point, and a claim that holds on the
// mean holds; a bound equal to the point holds for <= and fails for <.
TEST(ClaimsTest, ZeroVarianceMakesTheIntervalThePoint) {
  const MetricSamples s = samples({0.1, 0.1, 0.1});
  const ClaimVerdict v = check_claim(value_claim(ClaimOp::kLessEqual, 0.1), s);
  EXPECT_EQ(v.level, ClaimLevel::kHolds);
  EXPECT_EQ(v.interval_kind, ClaimIntervalKind::kPoint);
  EXPECT_EQ(v.interval.low, 0.1);
  EXPECT_EQ(v.interval.high, 0.1);
  EXPECT_EQ(check_claim(value_claim(ClaimOp::kLess, 0.1), s).level, ClaimLevel::kFails);

  // Both sides of a metric claim without spread: the difference is the point.
  const MetricSamples both = samples({1.0, 1.0}, {4.0, 4.0});
  const ClaimVerdict m = check_claim(metric_claim(ClaimOp::kLessEqual, 0.25), both);
  EXPECT_EQ(m.level, ClaimLevel::kHolds);
  EXPECT_EQ(m.interval_kind, ClaimIntervalKind::kPoint);
  EXPECT_EQ(m.interval.low, 0.0);
  EXPECT_EQ(m.interval.high, 0.0);
}

// A single seed has no interval: a claim holding on its mean holds on the mean only, saying so.
TEST(ClaimsTest, ASingleSeedHoldsOnTheMeanAtMost) {
  const ClaimVerdict v = check_claim(value_claim(ClaimOp::kLessEqual, 5.0), samples({2.0}));
  EXPECT_TRUE(v.holds);
  EXPECT_EQ(v.level, ClaimLevel::kHoldsOnMean);
  EXPECT_EQ(v.interval_kind, ClaimIntervalKind::kNone);
  EXPECT_EQ(v.reason, "1 seed: no interval");
  EXPECT_TRUE(std::isnan(v.interval.low));
  // One side of a metric claim with one seed is enough to have none.
  const ClaimVerdict m =
      check_claim(metric_claim(ClaimOp::kLessEqual, 1.0), samples({1.0, 1.2}, {5.0}));
  EXPECT_EQ(m.level, ClaimLevel::kHoldsOnMean);
  EXPECT_EQ(m.interval_kind, ClaimIntervalKind::kNone);
  EXPECT_EQ(check_claim(value_claim(ClaimOp::kLessEqual, 1.0), samples({2.0})).level,
            ClaimLevel::kFails);
}

// `a.m <= 0.5 * b.m` with a = {1, 2, 3} and b = {10, 12, 14}: 0.5 b = {5, 6, 7}; both have
// s^2 = 1 over 3 seeds, so the standard error is sqrt(1/3 + 1/3) = sqrt(2/3) and Welch's dof
// (2/3)^2 / (2 (1/3)^2 / 2) = 4 exactly: a - 0.5 b = 2 - 6 = -4, half width
// t(0.975, 4) sqrt(2/3) = 2.266958: [-6.266958, -1.733042], wholly below 0: holds.
// With b = {4, 6, 8} (0.5 b = {2, 3, 4}) the difference is -1 with the same half width:
// [-3.266958, 1.266958] reaches over 0: holds on the mean.
TEST(ClaimsTest, AMetricClaimIsJudgedOnWelchsIntervalOfTheDifference) {
  const double half = kT975Dof4 * std::sqrt(2.0 / 3.0);
  EXPECT_NEAR(half, 2.266958, 1e-6);
  const Claim claim = metric_claim(ClaimOp::kLessEqual, 0.5);
  const ClaimVerdict v = check_claim(claim, samples({1.0, 2.0, 3.0}, {10.0, 12.0, 14.0}));
  EXPECT_TRUE(v.holds);
  EXPECT_EQ(v.level, ClaimLevel::kHolds);
  EXPECT_EQ(v.interval_kind, ClaimIntervalKind::kWelch);
  EXPECT_DOUBLE_EQ(v.bound, 6.0);
  EXPECT_DOUBLE_EQ(v.estimate, -4.0);
  EXPECT_EQ(v.interval_bound, 0.0);
  EXPECT_NEAR(v.dof, 4.0, 1e-12);
  EXPECT_NEAR(v.interval.low, -6.266958, kTableTolerance);
  EXPECT_NEAR(v.interval.high, -1.733042, kTableTolerance);

  const ClaimVerdict weak = check_claim(claim, samples({1.0, 2.0, 3.0}, {4.0, 6.0, 8.0}));
  EXPECT_TRUE(weak.holds);
  EXPECT_EQ(weak.level, ClaimLevel::kHoldsOnMean);
  EXPECT_NEAR(weak.interval.low, -3.266958, kTableTolerance);
  EXPECT_NEAR(weak.interval.high, 1.266958, kTableTolerance);
  EXPECT_EQ(weak.reason, "lhs - bound: 95 % interval [-3.26696, 1.26696] reaches over 0");

  // The mean rule is unchanged: 2 against 0.5 * 3 fails.
  const ClaimVerdict fails = check_claim(claim, samples({1.0, 2.0, 3.0}, {2.0, 3.0, 4.0}));
  EXPECT_EQ(fails.level, ClaimLevel::kFails);
  EXPECT_EQ(fails.reason, "mean 2, bound 1.5");
}

TEST(ClaimsTest, AMissingMetricFails) {
  const ClaimVerdict v = check_claim(metric_claim(ClaimOp::kLess, 1.0), samples({1.0, 2.0}));
  EXPECT_EQ(v.level, ClaimLevel::kFails);
  EXPECT_EQ(v.reason, "b.m not reported");
  EXPECT_EQ(check_claim(value_claim(ClaimOp::kLess, 1.0), {}).reason, "a.m not reported");
}

class ClaimsFileTest : public ::testing::Test {
 protected:
  ClaimsFileTest() : registry_(make_builtin_registry()) {}
  const TaskDescription& task() const { return registry_.get("moving-contact").describe(); }
  ClaimsFile parse(const std::string& text) const { return parse_claims(text, "mc.toml", task()); }
  // The message of parsing `text`, "" when it parses.
  std::string error_of(const std::string& text) const {
    try {
      parse(text);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  TaskRegistry registry_;
};

TEST_F(ClaimsFileTest, VariantsParseWithTheirOverridesAndControllers) {
  const ClaimsFile f = parse(R"(claims = [ { lhs = "fb.force_rms_n", op = "<=", rhs = 9.0 } ]

[[variant]]
name = "soft"
why = "a softer environment"
set = { env.stiffness_n_per_m = 2000, rc = { epsilon = 0.9 } }
claims = [
  { lhs = "fb+ff.force_rms_n", op = "<=", rhs = 1.0 },
]

[[variant]]
name = "ratio_2"
set = { duration_s = 6 }
claims = [ { lhs = "fb+ff.force_rms_n", op = "<", rhs = "fb.force_rms_n", factor = 0.5 } ]
)");
  ASSERT_EQ(f.claims.size(), 1U);
  ASSERT_EQ(f.variants.size(), 2U);
  const ClaimVariant& soft = f.variants[0];
  EXPECT_EQ(soft.name, "soft");
  EXPECT_EQ(soft.why, "a softer environment");
  EXPECT_EQ(soft.origin, "mc.toml:3:1");
  ASSERT_EQ(soft.overrides.size(), 2U);
  EXPECT_EQ(soft.overrides[0].name, "env.stiffness_n_per_m");
  EXPECT_EQ(soft.overrides[1].name, "rc.epsilon");
  ASSERT_EQ(soft.claims.size(), 1U);
  EXPECT_EQ(soft.claims[0].origin, "mc.toml:8:3");
  // It runs only the controllers its claims name, in the task's order.
  EXPECT_EQ(soft.controllers(task()), std::vector<std::string>{"fb+ff"});
  EXPECT_EQ(f.variants[1].controllers(task()), (std::vector<std::string>{"fb", "fb+ff"}));
  EXPECT_EQ(f.variants[1].claims[0].text(), "fb+ff.force_rms_n < 0.5 * fb.force_rms_n");
}

TEST_F(ClaimsFileTest, BadVariantsAreRefusedWithFileLineAndColumn) {
  const std::string claim = R"(claims = [ { lhs = "fb.force_rms_n", op = "<=", rhs = 9.0 } ])";
  struct Case {
    std::string text;
    std::string message;
  };
  const std::vector<Case> cases{
      {"[[variant]]\nname = \"a\"\nset = { duration_s = 6 }\n" + claim + "\nfoo = 1\n",
       "mc.toml:5:7: unknown key 'variant.foo' (known: name, why, set, claims)"},
      {"[[variant]]\nset = { duration_s = 6 }\n" + claim + "\n",
       "mc.toml:1:1: a variant needs a 'name'"},
      {"[[variant]]\nname = \"Fig 2\"\nset = { duration_s = 6 }\n" + claim + "\n",
       "mc.toml:2:8: 'variant.name' expects lower-case letters, digits and '.', '_', '-'"},
      {"[[variant]]\nname = \"a\"\n" + claim + "\n",
       "mc.toml:1:1: variant 'a' has no 'set': without overrides it is the default scenario"},
      {"[[variant]]\nname = \"a\"\nset = {}\n" + claim + "\n",
       "mc.toml:3:7: variant 'a' sets no parameter"},
      {"[[variant]]\nname = \"a\"\nset = { rc.nope = 1 }\n" + claim + "\n",
       "mc.toml:3:19: unknown parameter 'rc.nope'"},
      {"[[variant]]\nname = \"a\"\nset = { rc.epsilon = 1.5 }\n" + claim + "\n",
       "mc.toml:3:22: 'rc.epsilon' must be in"},
      {"[[variant]]\nname = \"a\"\nset = { duration_s = 6 }\n",
       "mc.toml:1:1: variant 'a' has no 'claims'"},
      {"[[variant]]\nname = \"a\"\nset = { duration_s = 6 }\nclaims = []\n",
       "mc.toml:4:10: variant 'a' has no claims"},
      {"[[variant]]\nname = \"a\"\nset = { duration_s = 6 }\n"
       "claims = [ { lhs = \"pid.force_rms_n\", op = \"<\", rhs = 1 } ]\n",
       "mc.toml:4:12: unknown controller 'pid' for task 'moving-contact'"},
      {"[[variant]]\nname = \"a\"\nset = { duration_s = 6 }\n" + claim +
           "\n[[variant]]\nname = \"a\"\nset = { duration_s = 8 }\n" + claim + "\n",
       "mc.toml:5:1: variant 'a' is declared twice (first at mc.toml:1:1)"},
      {"variant = 3\n", "mc.toml:1:11: 'variant' expects tables"},
      {"variants = []\n", "mc.toml:1:12: unknown key 'variants' (known: claims, quick, variant)"},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(c.text);
    EXPECT_NE(message.find(c.message), std::string::npos)
        << "text:\n"
        << c.text << "\nmessage: " << message << "\nexpected: " << c.message;
  }
}

// Every registered task's claims file in the source tree parses against its task (what the
// bench would refuse with exit 2 is caught here); chair-push's Fig 2.7 claim is made on Fig 2.7's
// setting, the straight push with the right hand.
TEST(ClaimsFiles, EveryTasksFileParsesAndChairPushHasItsFig27Variant) {
  const TaskRegistry registry = make_builtin_registry();
  const std::filesystem::path dir = std::filesystem::path(TANDEM_SOURCE_DIR) / "tasks" / "claims";
  int files = 0;
  for (const Task* task : registry.tasks()) {
    const auto path = dir / (task->describe().name + ".toml");
    if (!std::filesystem::exists(path)) continue;
    ++files;
    EXPECT_NO_THROW(load_claims(path, task->describe())) << path;
  }
  EXPECT_GT(files, 0);
  const Task& chair = registry.get("chair-push");
  const ClaimsFile f = load_claims(dir / "chair-push.toml", chair.describe());
  ASSERT_EQ(f.variants.size(), 1U);
  const ClaimVariant& fig = f.variants[0];
  EXPECT_EQ(fig.name, "fig2.7");
  std::vector<std::string> set;
  for (const auto& o : fig.overrides) set.push_back(o.name + "=" + std::get<std::string>(o.value));
  // A TOML table's keys come in name order.
  EXPECT_EQ(set, (std::vector<std::string>{"grasp.hands=right", "path.kind=straight"}));
  EXPECT_EQ(fig.controllers(chair.describe()),
            (std::vector<std::string>{"chair-control", "open-loop"}));
  ASSERT_FALSE(fig.claims.empty());
  EXPECT_EQ(fig.claims[0].text(), "chair-control.lateral_rms_m <= 0.3 * open-loop.lateral_rms_m");
}

}  // namespace
}  // namespace tandem
