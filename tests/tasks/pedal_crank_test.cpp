// pedal-crank (P2 IV-A, Fig 5-6): two arms (ARMAR-III's, or two LWRs) push the two pedals of a
// crank in counter-phase, each under its own periodic DMP whose x amplitude is too small to keep
// contact. The claims are tested at the defaults of both robots and, on the LWRs, at the other
// settings where they hold; tasks/README.md lists where they stop holding.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

RunOutcome run_crank(const std::string& controller,
                     const std::map<std::string, std::string>& set = {}, std::uint64_t seed = 1) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("pedal-crank");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), seed,
                  RunSettings{});
}

std::string describe(const RunOutcome& o) {
  const MetricSet& m = o.result.metrics;
  return o.result.status.to_string() + ": force rms " + std::to_string(m.get("force_rms_n")) +
         " N, contact " + std::to_string(m.get("right_contact_fraction")) + " / " +
         std::to_string(m.get("left_contact_fraction")) + ", crank " +
         std::to_string(m.get("crank_speed_rad_s")) + " rad/s";
}

const std::map<std::string, std::string> kLwr = {{"robots", "lwr-pair"}};

std::map<std::string, std::string> with(std::map<std::string, std::string> settings,
                                        const std::map<std::string, std::string>& more) {
  settings.insert(more.begin(), more.end());
  return settings;
}

// The DMP alone (x amplitude 0.8 of the radius) loses its pedal in every period, both arms, both
// robots.
TEST(PedalCrank, DmpAloneLosesContactEveryPeriod) {
  for (const auto& robots : {std::map<std::string, std::string>{}, kLwr}) {
    const RunOutcome none = run_crank("none", robots);
    ASSERT_EQ(none.result.cycles.size(), 25U) << describe(none);
    for (const MetricSet& period : none.result.cycles) {
      EXPECT_LT(period.get("right_contact_fraction"), 0.95) << describe(none);
      EXPECT_LT(period.get("left_contact_fraction"), 0.95) << describe(none);
    }
    EXPECT_EQ(none.result.metrics.get("periods_contact_lost"), 25.0);
    EXPECT_EQ(none.result.status.kind, StatusKind::kFailed);
  }
}

// fb+ff at `settings`: each arm keeps its pedal over at least 95 % of the last five periods, its
// true force error is at most `ratio` of fb's, and the crank's mean speed is within 5 % of the
// DMPs' Omega; fb alone loses contact.
void expect_claims(const std::map<std::string, std::string>& settings, double ratio,
                   std::uint64_t seed = 1) {
  const RunOutcome fb = run_crank("fb", settings, seed);
  const RunOutcome ff = run_crank("fb+ff", settings, seed);
  const MetricSet& f = ff.result.metrics;
  const MetricSet& b = fb.result.metrics;
  EXPECT_TRUE(ff.result.status.is_ok()) << describe(ff);
  for (const char* arm : {"right", "left"}) {
    const std::string contact = std::string(arm) + "_contact_fraction";
    const std::string rms = std::string(arm) + "_force_rms_n";
    EXPECT_GE(f.get(contact), 0.95) << arm << ": " << describe(ff);
    EXPECT_LE(f.get(rms), ratio * b.get(rms))
        << arm << ": " << describe(fb) << "; " << describe(ff);
  }
  EXPECT_LE(f.get("crank_speed_error"), 0.05) << describe(ff);
  EXPECT_LT(b.get("contact_fraction"), 0.95) << describe(fb);
}

// ARMAR-III at the defaults (epsilon 0.7, P2's robot setting), seeds 1 and 2: contact 0.99 to
// 1.0 for both arms with fb+ff against 0.74 with fb, the crank at 3.141 rad/s for
// Omega = 3.1416, the force error 0.63 of fb's (2.80 against 4.42 N): the robust Q filter leaves
// a steady error (P2 III), so the "at most half" holds at epsilon 0.95 (0.32, 1.43 N),
// not at 0.7; asserted: 0.75 and 0.5.
TEST(PedalCrank, ArmarKeepsContactAndTurnsTheCrankAtTheDmpSpeed) {
  expect_claims({}, 0.75);
  expect_claims({}, 0.75, 2);
}
TEST(PedalCrank, ArmarHalvesTheForceErrorAtEpsilon095) {
  expect_claims({{"rc.epsilon", "0.95"}}, 0.5);
}

// Other settings where ARMAR-III's claims hold (measured: radius 6 cm 0.72, axle friction
// 0.05 N m 0.70; contact at least 0.975). Asserted: 0.8.
TEST(PedalCrank, ArmarClaimsHoldAtOtherSettings) {
  expect_claims({{"crank.radius_m", "0.06"}}, 0.8);
  expect_claims({{"crank.friction_nm", "0.05"}}, 0.8);
}

// Two LWRs: contact 1.0 against 0.88, the crank at 3.141 rad/s, the force error 0.59 of fb's
// (2.32 against 3.93 N) at epsilon 0.7, 0.26 (1.01 N) at 0.95.
TEST(PedalCrank, LwrPairKeepsContactAndTurnsTheCrankAtTheDmpSpeed) {
  expect_claims(kLwr, 0.7);
  expect_claims(with(kLwr, {{"rc.epsilon", "0.95"}}), 0.5);
}

// Other settings where the claims hold on the LWRs (measured, fb+ff force error over fb's:
// radius 6 cm 0.68, 10 cm 0.62, axle friction 0.1 N m 0.70, 0.6 Hz 0.60, seed 2 0.59;
// contact at least 0.985, the crank within 0.6 % of Omega). Asserted: 0.8.
TEST(PedalCrank, LwrPairClaimsHoldAtOtherSettings) {
  const std::map<std::string, std::string> settings[] = {{{"crank.radius_m", "0.06"}},
                                                         {{"crank.radius_m", "0.1"}},
                                                         {{"crank.friction_nm", "0.1"}},
                                                         {{"dmp.frequency_hz", "0.6"}}};
  for (const auto& setting : settings) {
    SCOPED_TRACE(setting.begin()->first + "=" + setting.begin()->second);
    expect_claims(with(kLwr, setting), 0.8);
  }
  SCOPED_TRACE("seed 2");
  expect_claims(kLwr, 0.8, 2);
}

// A crank radius the hands cannot follow is refused before the run, naming the largest that
// they can; a reference that would need a pull is refused.
TEST(PedalCrank, BadInputIsRefusedNamingTheParameter) {
  try {
    run_crank("fb+ff", {{"crank.radius_m", "0.1"}});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("crank.radius_m = 0.1 is out of reach"), std::string::npos) << what;
    EXPECT_NE(what.find("up to crank.radius_m = 0.08"), std::string::npos) << what;
  }
  try {
    run_crank("fb+ff", with(kLwr, {{"crank.radius_m", "0.3"}}));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("crank.radius_m = 0.3 is out of reach"), std::string::npos) << what;
    EXPECT_NE(what.find("up to crank.radius_m = 0.18"), std::string::npos) << what;
  }
  try {
    run_crank("fb+ff", {{"force.amplitude_n", "9"}});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("force.amplitude_n = 9 must be at most force.mean_n"),
              std::string::npos)
        << e.what();
  }
}

// Same seed, byte-identical trace; another seed draws other force noise.
TEST(PedalCrank, SameSeedGivesAByteIdenticalTrace) {
  const std::string first = run_crank("fb+ff", {{"periods", "2"}}).trace.to_csv();
  const std::string second = run_crank("fb+ff", {{"periods", "2"}}).trace.to_csv();
  const std::string other = run_crank("fb+ff", {{"periods", "2"}}, 2).trace.to_csv();
  EXPECT_GT(first.size(), 1000U);
  EXPECT_EQ(first, second);
  EXPECT_NE(first, other);
}

}  // namespace
}  // namespace tandem
