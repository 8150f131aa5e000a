// pot-stir (P3 IV-B, Fig 5-6): a KUKA LWR in Bullet stirs a round pot offset from the
// demonstration, pressing its wall by radial force control with RC or RRRC. The claims of P3
// that reproduce here are tested; those that do not (RRRC in full contact by cycle 2, offsets
// towards -x or -y) are measured in tasks/README.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

RunOutcome run_stir(const std::string& controller,
                    const std::map<std::string, std::string>& set = {}) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("pot-stir");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), 1, RunSettings{});
}

std::string describe(const RunOutcome& o) {
  std::string s = o.result.status.to_string() + ", per cycle (force rms, contact fraction):";
  for (const MetricSet& m : o.result.cycles) {
    s += " (" + std::to_string(m.get("force_rms_n")) + ", " +
         std::to_string(m.get("contact_fraction")) + ")";
  }
  return s;
}

// Offsets (x, y) of the pot from the demonstration's centre where the claims hold: the paper's
// 2 / 3 cm, 4 cm along +y and 4 cm diagonally (2.8 / 2.8 cm).
const std::map<std::string, std::string> kOffsets[] = {
    {{"pot.offset_x_m", "0.02"}, {"pot.offset_y_m", "0.03"}},
    {{"pot.offset_x_m", "0"}, {"pot.offset_y_m", "0.04"}},
    {{"pot.offset_x_m", "0.028"}, {"pot.offset_y_m", "0.028"}},
};

// RC learns once per cycle from the displacement it applied (P3 eq 13): the gap to the new wall
// (up to 6 cm) closes by about (K_f + L) F_d = 7.5 mm per cycle, so full contact (95 % of a
// cycle) comes late (measured: cycle 8, or not within 8). RRRC learns within the cycle and gets
// there first (measured: cycle 4 at each offset). P3 has RC at 6 and RRRC at 2; the test asserts
// RC at 4 or later and RRRC strictly before RC.
TEST(PotStir, RrrcReachesFullContactBeforeRc) {
  for (const auto& offset : kOffsets) {
    SCOPED_TRACE("offset " + offset.at("pot.offset_x_m") + ", " + offset.at("pot.offset_y_m"));
    const RunOutcome rc = run_stir("rc", offset);
    const RunOutcome rrrc = run_stir("rrrc", offset);
    ASSERT_EQ(rc.result.cycles.size(), 8U) << describe(rc);
    ASSERT_EQ(rrrc.result.cycles.size(), 8U) << describe(rrrc);
    const double rc_full = rc.result.metrics.get("full_contact_cycle");
    const double rrrc_full = rrrc.result.metrics.get("full_contact_cycle");
    EXPECT_GE(rc_full, 4.0) << describe(rc);
    EXPECT_LT(rrrc_full, rc_full) << describe(rc) << describe(rrrc);
    EXPECT_LE(rrrc_full, 4.0) << describe(rrrc);
    // Once in full contact RRRC's radial force error stays under half the 5 N reference.
    EXPECT_LT(rrrc.result.cycles.back().get("force_rms_n"), 2.5) << describe(rrrc);
  }
}

// The learned radial compensation of the last cycle, one value per trace row.
std::vector<double> last_cycle_compensation(const RunOutcome& o) {
  const int cycle = o.trace.find_column("cycle");
  const int compensation = o.trace.find_column("compensation_m");
  std::vector<double> values;
  if (cycle < 0 || compensation < 0 || o.trace.rows() == 0) return values;
  const double last = o.trace.value(o.trace.rows() - 1, cycle);
  for (std::size_t row = 0; row < o.trace.rows(); ++row) {
    if (o.trace.value(row, cycle) == last) values.push_back(o.trace.value(row, compensation));
  }
  return values;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  double ma = 0.0;
  double mb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    ma += a[i] / static_cast<double>(n);
    mb += b[i] / static_cast<double>(n);
  }
  double ab = 0.0;
  double aa = 0.0;
  double bb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  return ab / std::sqrt(aa * bb);
}

// P3 Fig 8: RC and RRRC learn the same radial compensation; their last cycles' compensations
// (over the cycle's phase, same sampling) correlate at 0.9 or more (measured 0.990 at the paper's
// 2 / 3 cm, 0.969 at (0, 4), 0.992 at (4, 0) and 0.983 at (2.8, -2.8) cm). Where it stops
// holding: towards -x and -y, where neither reaches full contact in 8 cycles (0.891 at
// (-2.8, -2.8) and 0.666 at (-4, 0) cm; README).
TEST(PotStir, RcAndRrrcLearnTheSameCompensation) {
  const std::map<std::string, std::string> offsets[] = {
      {{"pot.offset_x_m", "0.02"}, {"pot.offset_y_m", "0.03"}},
      {{"pot.offset_x_m", "0"}, {"pot.offset_y_m", "0.04"}},
      {{"pot.offset_x_m", "0.04"}, {"pot.offset_y_m", "0"}},
      {{"pot.offset_x_m", "0.028"}, {"pot.offset_y_m", "-0.028"}},
  };
  for (const auto& offset : offsets) {
    SCOPED_TRACE("offset " + offset.at("pot.offset_x_m") + ", " + offset.at("pot.offset_y_m"));
    const std::vector<double> rc = last_cycle_compensation(run_stir("rc", offset));
    const std::vector<double> rrrc = last_cycle_compensation(run_stir("rrrc", offset));
    ASSERT_GT(rc.size(), 100U);
    ASSERT_EQ(rc.size(), rrrc.size());
    EXPECT_GE(correlation(rc, rrrc), 0.9);
  }
}

// A pot that does not contain the demonstration's centre (where the spoon starts) is refused.
TEST(PotStir, StartOutsideThePotIsRefused) {
  try {
    run_stir("rc", {{"pot.offset_x_m", "0.05"}, {"pot.radius_m", "0.05"}});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pot.offset_x_m = 0.05"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not inside the pot"), std::string::npos) << e.what();
  }
}

// Same seed, byte-identical trace.
TEST(PotStir, SameSeedGivesAByteIdenticalTrace) {
  const std::string first = run_stir("rrrc", {{"cycles", "2"}}).trace.to_csv();
  const std::string second = run_stir("rrrc", {{"cycles", "2"}}).trace.to_csv();
  EXPECT_GT(first.size(), 1000U);
  EXPECT_EQ(first, second);
}

}  // namespace
}  // namespace tandem
