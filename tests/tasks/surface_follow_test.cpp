// surface-follow (P3 IV-A, Fig 1-2): a KUKA LWR in Bullet rolls along an unknown triangle-shaped
// surface at 5 N under admittance force control alone (`fb`), with ILC, or with RRILC. The claims
// of P3 that reproduce here are tested; the two that do not (RRILC keeps contact in cycle 1, and
// its cycle-1 force error is at most half of ILC's) are measured in tasks/README.md.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

RunOutcome run_follow(const std::string& controller,
                      const std::map<std::string, std::string>& set = {},
                      const RunSettings& settings = {}) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("surface-follow");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), 1, settings);
}

double cycle(const RunOutcome& o, int index, const char* metric) {
  return o.result.cycles.at(static_cast<std::size_t>(index)).get(metric);
}

std::string describe(const RunOutcome& o) {
  std::string s = o.result.status.to_string() + ", per cycle (force rms, contact lost):";
  for (const MetricSet& m : o.result.cycles) {
    s += " (" + std::to_string(m.get("force_rms_n")) + ", " +
         std::to_string(m.get("contact_lost_s")) + ")";
  }
  return s;
}

// Peaks of 3, 5 (the default) and 8 cm on the 15 cm wide triangle.
const char* const kPeaks[] = {"0.03", "0.05", "0.08"};

// ILC's first cycle has no feed-forward yet (s_0 = 0): it is the admittance alone, bit for bit,
// and like it loses contact after the apex, where the surface falls away faster than the
// admittance's integral can follow (P3: "the standard ILC lost the contact with the surface").
// Every cycle starts from the same state in a fresh world, so fb's cycles are identical.
TEST(SurfaceFollow, IlcLosesContactInItsFirstCycleAsTheAdmittanceAlone) {
  for (const char* peak : kPeaks) {
    SCOPED_TRACE(std::string("peak ") + peak + " m");
    const RunOutcome fb = run_follow("fb", {{"surface.peak_m", peak}});
    const RunOutcome ilc = run_follow("ilc", {{"surface.peak_m", peak}});
    ASSERT_EQ(fb.result.cycles.size(), 5U) << describe(fb);
    ASSERT_EQ(ilc.result.cycles.size(), 5U) << describe(ilc);
    EXPECT_EQ(cycle(ilc, 0, "force_rms_n"), cycle(fb, 0, "force_rms_n"));
    // At least 5 control ticks below 0.5 N (measured 0.10 s at 3 cm to 0.86 s at 8 cm).
    EXPECT_GE(cycle(ilc, 0, "contact_lost_s"), 0.05) << describe(ilc);
    for (int l = 1; l < 5; ++l) {
      EXPECT_EQ(cycle(fb, l, "force_rms_n"), cycle(fb, 0, "force_rms_n")) << l;
    }
  }
}

// The learners beat the admittance alone in every cycle after the first; RRILC, which learns
// within the cycle, is better than ILC in cycle 1; after five cycles the two are within a factor
// of 2 of each other (P3 Fig 2: "after five repetitions, the results were virtually identical").
TEST(SurfaceFollow, LearnersBeatTheAdmittanceAndMeetAfterFiveCycles) {
  for (const char* peak : kPeaks) {
    SCOPED_TRACE(std::string("peak ") + peak + " m");
    const RunOutcome fb = run_follow("fb", {{"surface.peak_m", peak}});
    const RunOutcome ilc = run_follow("ilc", {{"surface.peak_m", peak}});
    const RunOutcome rrilc = run_follow("rrilc", {{"surface.peak_m", peak}});
    ASSERT_EQ(rrilc.result.cycles.size(), 5U) << describe(rrilc);
    for (int l = 1; l < 5; ++l) {
      EXPECT_LT(cycle(ilc, l, "force_rms_n"), cycle(fb, l, "force_rms_n")) << l << describe(ilc);
      EXPECT_LT(cycle(rrilc, l, "force_rms_n"), cycle(fb, l, "force_rms_n"))
          << l << describe(rrilc);
    }
    EXPECT_LT(cycle(rrilc, 0, "force_rms_n"), cycle(ilc, 0, "force_rms_n")) << describe(rrilc);
    const double ratio = cycle(rrilc, 4, "force_rms_n") / cycle(ilc, 4, "force_rms_n");
    EXPECT_GT(ratio, 0.5) << describe(ilc) << describe(rrilc);
    EXPECT_LT(ratio, 2.0) << describe(ilc) << describe(rrilc);
  }
}

// Same seed, byte-identical trace.
TEST(SurfaceFollow, SameSeedGivesAByteIdenticalTrace) {
  const std::string first = run_follow("rrilc", {{"cycles", "2"}}).trace.to_csv();
  const std::string second = run_follow("rrilc", {{"cycles", "2"}}).trace.to_csv();
  EXPECT_GT(first.size(), 1000U);
  EXPECT_EQ(first, second);
}

}  // namespace
}  // namespace tandem
