// moving-contact (P2 IV, Fig 2-4): the paper's claims on small scenarios.
#include "tandem/tasks/moving_contact.hpp"

#include <gtest/gtest.h>

#include "tandem/core/input_error.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"

namespace tandem {
namespace {

constexpr std::uint64_t kSeed = 7;

RunOutcome run(const Task& task, std::string_view controller,
               const std::vector<std::string>& sets) {
  std::vector<ParamOverride> overrides;
  for (const auto& s : sets) overrides.push_back(parse_set_argument(s));
  const ParamSet params = resolve_params(task.describe(), overrides);
  return run_task(task, controller, params, kSeed);
}

// The force error of a run that did not diverge (it may have missed its goal).
double force_rms(const Task& task, std::string_view controller,
                 const std::vector<std::string>& sets) {
  const RunOutcome outcome = run(task, controller, sets);
  EXPECT_NE(outcome.result.status.kind, StatusKind::kDiverged) << outcome.result.status.to_string();
  return outcome.result.metrics.get("force_rms_n");
}

TEST(MovingContact, DescribesItsControllersAndParameters) {
  const auto task = make_moving_contact_task();
  const TaskDescription& d = task->describe();
  EXPECT_EQ(d.name, "moving-contact");
  EXPECT_EQ(d.controllers, (std::vector<std::string>{"fb", "fb+ff"}));
  for (const char* name :
       {"object.waveform", "object.amplitude_m", "object.frequency_hz", "noise.position_m",
        "rc.epsilon", "rc.k_rc", "fb.k", "env.stiffness_n_per_m", "duration_s"}) {
    EXPECT_NE(d.find_param(name), nullptr) << name;
  }
  for (const auto& spec : d.params) EXPECT_EQ(spec.check(spec.default_value), "") << spec.name;
}

// P2 Fig 2: the feed-forward term reduces the force error about 25 times. The margin asked here
// is 15 (the default scenario gives about 24: see the fb and fb+ff runs below).
TEST(MovingContact, FeedforwardBeatsFeedbackFifteenTimesOnASine) {
  const auto task = make_moving_contact_task();
  const double fb = force_rms(*task, "fb", {});
  const double ff = force_rms(*task, "fb+ff", {});
  EXPECT_GT(fb, 1.0);  // the initial DMP amplitude is wrong: feedback alone leaves newtons
  EXPECT_GE(fb / ff, 15.0) << "fb " << fb << " N, fb+ff " << ff << " N";
}

// The claim beyond the default scenario: object frequencies 0.25-2 Hz and contact stiffnesses
// 250-2000 N/m. Seen: ratios 12-30, the weakest (11.6) at 0.25 Hz and 2000 N/m, where the slow
// object gives RC few periods in 30 s; a factor 10 is asked everywhere.
TEST(MovingContact, FeedforwardWinsOverFrequenciesAndStiffnesses) {
  const auto task = make_moving_contact_task();
  for (const char* f : {"0.25", "1", "2"}) {
    for (const char* k : {"250", "2000"}) {
      const std::vector<std::string> sets{std::string("object.frequency_hz=") + f,
                                          std::string("env.stiffness_n_per_m=") + k};
      const double fb = force_rms(*task, "fb", sets);
      const double ff = force_rms(*task, "fb+ff", sets);
      EXPECT_GE(fb / ff, 10.0) << f << " Hz, " << k << " N/m: fb " << fb << ", fb+ff " << ff;
    }
  }
}

// The goal is the force error: fb+ff meets it, feedback alone misses it and says so, and a
// learning gain that makes RC unstable (P2 eq 12: k_RC = 0.2) never reports ok.
TEST(MovingContact, StatusSaysWhetherTheForceGoalWasMet) {
  const auto task = make_moving_contact_task();
  EXPECT_EQ(run(*task, "fb+ff", {}).result.status.to_string(), "ok");
  const Status fb = run(*task, "fb", {}).result.status;
  EXPECT_EQ(fb.kind, StatusKind::kFailed);
  EXPECT_EQ(fb.reason.rfind("force_rms_n ", 0), 0U) << fb.reason;
  EXPECT_NE(fb.reason.find("> 1 (goal.force_rms_n)"), std::string::npos) << fb.reason;
  const Status unstable = run(*task, "fb+ff", {"rc.k_rc=0.2"}).result.status;
  EXPECT_NE(unstable.kind, StatusKind::kOk) << unstable.to_string();
  // The bound is the scenario's: a looser goal turns the feedback run into a success.
  EXPECT_EQ(run(*task, "fb", {"goal.force_rms_n=10"}).result.status.to_string(), "ok");
}

// P2 Fig 3: a complex waveform and 1 cm position noise: feed-forward still wins. Noise sets a
// floor for both, so the margin is 3 (about 10 seen).
TEST(MovingContact, FeedforwardStillWinsWithComplexWaveformAndNoise) {
  const auto task = make_moving_contact_task();
  const std::vector<std::string> sets{"object.waveform=complex", "noise.position_m=0.01"};
  const double fb = force_rms(*task, "fb", sets);
  const double ff = force_rms(*task, "fb+ff", sets);
  EXPECT_GE(fb / ff, 3.0) << "fb " << fb << " N, fb+ff " << ff << " N";
}

// P2 IV: without noise the steady error falls as epsilon rises towards 1. The steady RC error is
// proportional to (1 - eps) / eps, so each step below shrinks it clearly (by > 20 %).
TEST(MovingContact, SteadyErrorFallsAsEpsilonRisesTowardsOne) {
  const auto task = make_moving_contact_task();
  double previous = 0.0;
  for (const char* eps : {"0.7", "0.85", "0.95", "0.99"}) {
    const double rms = force_rms(*task, "fb+ff", {std::string("rc.epsilon=") + eps});
    if (previous > 0.0) {
      EXPECT_LT(rms, 0.8 * previous) << "epsilon " << eps;
    }
    previous = rms;
  }
}

TEST(MovingContact, OnePeriodPerCycleAndTheTraceHasOneRowPerTick) {
  const auto task = make_moving_contact_task();
  const ParamSet params = resolve_params(task->describe(), {parse_set_argument("duration_s=6")});
  const RunOutcome outcome = run_task(*task, "fb+ff", params, kSeed);
  EXPECT_EQ(outcome.result.cycles.size(), 3U);  // 6 s at 0.5 Hz
  EXPECT_EQ(outcome.trace.rows(), 6000U);       // 1 kHz
  EXPECT_EQ(outcome.result.physics_steps, 6000);
  EXPECT_EQ(outcome.result.control_ticks, 6000);
  EXPECT_EQ(outcome.result.plant, Plant::kAnalytic);
  EXPECT_NE(outcome.trace.find_column("force_error_n"), -1);
}

TEST(MovingContact, TooShortARunIsAnInputError) {
  const auto task = make_moving_contact_task();
  const ParamSet params = resolve_params(task->describe(), {parse_set_argument("duration_s=3")});
  try {
    run_task(*task, "fb", params, kSeed);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "'duration_s' must cover at least two object periods (>= 4 s), got 3");
  }
}

}  // namespace
}  // namespace tandem
