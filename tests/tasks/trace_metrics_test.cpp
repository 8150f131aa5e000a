// column_stats (the metrics re-derived from a trace) and WindowStats (the running statistics the
// tasks keep in their loop) against closed forms, and against each other bit for bit.
#include "tandem/tasks/trace_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/episode.hpp"

namespace tandem {
namespace {

// One period of a sine of amplitude A sampled N times: mean 0 and RMS A / sqrt(2) exactly up to
// round-off (the samples of sin and sin^2 over whole periods sum to 0 and N/2 for N > 2).
TEST(TraceMetrics, ColumnStatsOfASinePeriodAreItsClosedForm) {
  TraceRecorder trace;
  const int column = trace.add_column("v");
  const int n = 1000;
  const double amplitude = 3.0;
  for (int i = 0; i < n; ++i) {
    trace.begin_row(i * 1e-3);
    trace.set(column, amplitude * std::sin(2.0 * std::numbers::pi * i / n));
  }
  const ColumnStats s = column_stats(trace, column, 0.0, 1.0);
  EXPECT_EQ(s.count, n);
  // Sums of 1000 terms of size <= 9: round-off below 1e-12.
  EXPECT_NEAR(s.mean, 0.0, 1e-12);
  EXPECT_NEAR(s.rms, amplitude / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.max_abs, amplitude, 1e-12);
}

TEST(TraceMetrics, TheWindowIsHalfOpenAndAnEmptyWindowIsZero) {
  TraceRecorder trace;
  const int column = trace.add_column("v");
  for (int i = 0; i < 10; ++i) {
    trace.begin_row(i * 0.5);  // exactly representable times 0, 0.5, ..., 4.5
    trace.set(column, static_cast<double>(i));
  }
  const ColumnStats s = column_stats(trace, column, 1.0, 2.0);  // rows at 1.0 and 1.5
  EXPECT_EQ(s.count, 2);
  EXPECT_EQ(s.mean, 2.5);
  EXPECT_EQ(s.max_abs, 3.0);
  EXPECT_EQ(s.rms, std::sqrt((4.0 + 9.0) / 2.0));
  const ColumnStats none = column_stats(trace, column, 10.0, 20.0);
  EXPECT_EQ(none.count, 0);
  EXPECT_EQ(none.rms, 0.0);
  EXPECT_EQ(none.mean, 0.0);
  EXPECT_EQ(none.max_abs, 0.0);
}

// The loop's running statistics and the trace's column statistics add the same values in the
// same order: the same bits, so a metric re-derived from trace.csv equals the reported one.
TEST(TraceMetrics, WindowStatsEqualColumnStatsBitForBit) {
  TraceRecorder trace;
  const int column = trace.add_column("v");
  WindowStats running;
  for (int i = 0; i < 777; ++i) {
    const double v = std::sin(0.37 * i) * std::exp(-1e-3 * i) - 0.1;
    trace.begin_row(i * 1e-3);
    trace.set(column, v);
    running.add(v);
  }
  const ColumnStats s = column_stats(trace, column, 0.0, 1.0);
  EXPECT_EQ(running.count, s.count);
  EXPECT_EQ(running.rms(), s.rms);
  EXPECT_EQ(running.mean(), s.mean);
  EXPECT_EQ(running.max_abs, s.max_abs);
  running.clear();
  EXPECT_EQ(running.count, 0);
  EXPECT_EQ(running.rms(), 0.0);
}

}  // namespace
}  // namespace tandem
