// Parameter resolution at the edges: TOML scenario files and --set overrides against a schema.
#include "tandem/tasks/scenario.hpp"

#include <gtest/gtest.h>

#include "input_error_message.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

TaskDescription demo_task() {
  TaskDescription task;
  task.name = "demo";
  task.controllers = {"a", "b"};
  task.params.push_back(ParamSpec::real("rc.epsilon", 0.95, {0.0, 1.0, true, false}, "", "eps"));
  task.params.push_back(ParamSpec::real("fb.k", 0.1, ParamRange::non_negative(), "m/N", "k"));
  task.params.push_back(ParamSpec::integer("dmp.kernels", 25, ParamRange::closed(2, 500), "N"));
  task.params.push_back(ParamSpec::flag("learn", true, "learning on"));
  task.params.push_back(
      ParamSpec::choice("object.waveform", "sine", {"sine", "complex"}, "waveform"));
  return task;
}

using test::message_of;

TEST(Scenario, DefaultsWhenNothingIsOverridden) {
  const ParamSet params = resolve_params(demo_task(), {});
  EXPECT_EQ(params.real("rc.epsilon"), 0.95);
  EXPECT_EQ(params.integer("dmp.kernels"), 25);
  EXPECT_TRUE(params.flag("learn"));
  EXPECT_EQ(params.choice("object.waveform"), "sine");
  EXPECT_EQ(params.entries().size(), 5U);
}

TEST(Scenario, TomlTablesGiveDottedNamesAndIntegersWidenToReals) {
  const Scenario scenario = parse_scenario(
      "task = \"demo\"\ncontroller = \"b\"\nlearn = false\n[rc]\nepsilon = 0.9\n"
      "[fb]\nk = 2\n[dmp]\nkernels = 30\n[object]\nwaveform = \"complex\"\n",
      "demo.toml");
  EXPECT_EQ(scenario.task.value(), "demo");
  EXPECT_EQ(scenario.controller.value(), "b");
  const ParamSet params = resolve_params(demo_task(), scenario.overrides);
  EXPECT_EQ(params.real("rc.epsilon"), 0.9);
  EXPECT_EQ(params.real("fb.k"), 2.0);
  EXPECT_EQ(params.integer("dmp.kernels"), 30);
  EXPECT_FALSE(params.flag("learn"));
  EXPECT_EQ(params.choice("object.waveform"), "complex");
}

TEST(Scenario, SetOverridesParseByTypeAndLaterOnesWin) {
  const ParamSet params = resolve_params(
      demo_task(),
      {parse_set_argument("rc.epsilon=0.5"), parse_set_argument("rc.epsilon=1"),
       parse_set_argument("dmp.kernels=7"), parse_set_argument("learn=false"),
       parse_set_argument("object.waveform=complex"), parse_set_argument("fb.k=1e-3")});
  EXPECT_EQ(params.real("rc.epsilon"), 1.0);
  EXPECT_EQ(params.integer("dmp.kernels"), 7);
  EXPECT_FALSE(params.flag("learn"));
  EXPECT_EQ(params.choice("object.waveform"), "complex");
  EXPECT_EQ(params.real("fb.k"), 1e-3);
}

TEST(Scenario, OutOfRangeInTomlNamesFileLineColumnParameterRangeAndValue) {
  const Scenario scenario = parse_scenario("# demo\n[rc]\n  epsilon = 1.7\n", "demo.toml");
  EXPECT_EQ(message_of([&] { resolve_params(demo_task(), scenario.overrides); }),
            "demo.toml:3:13: 'rc.epsilon' must be in (0, 1], got 1.7");
}

TEST(Scenario, UnknownParameterInTomlPointsAtTheKeyAndSuggests) {
  const Scenario scenario = parse_scenario("[rc]\nepsilom = 0.9\n", "demo.toml");
  EXPECT_EQ(message_of([&] { resolve_params(demo_task(), scenario.overrides); }),
            "demo.toml:2:1: unknown parameter 'rc.epsilom' for task 'demo' (did you mean "
            "'rc.epsilon'?)");
}

TEST(Scenario, WrongTypeInToml) {
  const Scenario text = parse_scenario("fb.k = \"fast\"\n", "demo.toml");
  EXPECT_EQ(message_of([&] { resolve_params(demo_task(), text.overrides); }),
            "demo.toml:1:8: 'fb.k' expects a number, got \"fast\"");
  const Scenario real_for_int = parse_scenario("dmp.kernels = 2.5\n", "demo.toml");
  EXPECT_EQ(message_of([&] { resolve_params(demo_task(), real_for_int.overrides); }),
            "demo.toml:1:15: 'dmp.kernels' expects an integer, got 2.5");
  const Scenario choice = parse_scenario("object.waveform = \"square\"\n", "demo.toml");
  EXPECT_EQ(message_of([&] { resolve_params(demo_task(), choice.overrides); }),
            "demo.toml:1:19: 'object.waveform' must be one of 'sine' or 'complex', got 'square'");
  EXPECT_EQ(message_of([] { parse_scenario("fb.k = [1, 2]\n", "demo.toml"); }),
            "demo.toml:1:8: 'fb.k' expects a number, integer, boolean or string, got an array");
}

TEST(Scenario, TomlSyntaxErrorNamesTheLocation) {
  const std::string message =
      message_of([] { parse_scenario("[rc]\nepsilon = = 1\n", "bad.toml"); });
  EXPECT_EQ(message.rfind("bad.toml:2:", 0), 0U) << message;
  EXPECT_NE(message.find("TOML syntax error"), std::string::npos) << message;
}

TEST(Scenario, SetErrorsNameTheArgument) {
  EXPECT_EQ(message_of([] { resolve_params(demo_task(), {parse_set_argument("fb.k=abc")}); }),
            "--set fb.k=abc: 'fb.k' expects a number, got 'abc'");
  EXPECT_EQ(message_of([] { resolve_params(demo_task(), {parse_set_argument("fb.k=-1")}); }),
            "--set fb.k=-1: 'fb.k' must be in [0, inf), got -1");
  EXPECT_EQ(message_of([] { resolve_params(demo_task(), {parse_set_argument("learn=yes")}); }),
            "--set learn=yes: 'learn' expects a boolean (true or false), got 'yes'");
  EXPECT_EQ(message_of([] { resolve_params(demo_task(), {parse_set_argument("dmp.kernels=1")}); }),
            "--set dmp.kernels=1: 'dmp.kernels' must be in [2, 500], got 1");
  EXPECT_EQ(message_of([] { resolve_params(demo_task(), {parse_set_argument("nope=1")}); }),
            "--set nope=1: unknown parameter 'nope' for task 'demo'");
  EXPECT_EQ(message_of([] { parse_set_argument("fb.k"); }),
            "--set fb.k: expected dotted.name=value, got no '='");
}

TEST(Scenario, MissingFileIsAnInputError) {
  EXPECT_EQ(message_of([] { load_scenario("no/such/file.toml"); }),
            "no/such/file.toml: cannot open scenario file");
}

// A required file parameter refuses "", an optional one takes it (no file) and any name.
TEST(Scenario, OptionalFileTakesTheEmptyName) {
  TaskDescription task = demo_task();
  task.params.push_back(ParamSpec::file("robot.urdf", "robots/lwr/lwr.urdf", "urdf"));
  task.params.push_back(ParamSpec::optional_file("dmp.from", "start DMP"));
  EXPECT_EQ(resolve_params(task, {}).file("dmp.from"), "");
  EXPECT_EQ(resolve_params(task, {parse_set_argument("dmp.from=a.json")}).file("dmp.from"),
            "a.json");
  EXPECT_EQ(resolve_params(task, {parse_set_argument("dmp.from=")}).file("dmp.from"), "");
  EXPECT_EQ(message_of([&] { resolve_params(task, {parse_set_argument("robot.urdf=")}); }),
            "--set robot.urdf=: 'robot.urdf' expects a file name, got \"\"");
}

TEST(ParamRange, IntervalNotation) {
  EXPECT_EQ((ParamRange{0.0, 1.0, true, false}).to_string(), "(0, 1]");
  EXPECT_EQ(ParamRange::non_negative().to_string(), "[0, inf)");
  EXPECT_FALSE((ParamRange{0.0, 1.0, true, false}).contains(0.0));
  EXPECT_TRUE((ParamRange{0.0, 1.0, true, false}).contains(1.0));
  EXPECT_FALSE(ParamRange::non_negative().contains(std::nan("")));
}

}  // namespace
}  // namespace tandem
