// The world-config loader on good input: the paper's example exactly as printed, the nested
// layout, every accepted spelling of DYNAMIC_MAP and INITIAL, world variables, COUNT, rand(),
// typed parameters, the simulation settings, dynamics plugins and "did you mean" warnings.
#include "expression.hpp"
#include "world.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

using namespace ascari;

namespace {

const std::string data_dir = ASCARI_TEST_DATA_DIR;
const std::string paper_example = data_dir + "/../configs/paper-example.yaml";

WorldConfig parse(const std::string& yaml, const LoadOverrides& overrides = {}) {
  return parse_world(yaml, "test.yaml", ".", overrides);
}

// The ConfigError's message, or a note that there was none.
std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// One unicycle behaviour and whatever agents the test adds.
std::string unicycle_world(const std::string& agents, const std::string& settings = "") {
  return "WORLD:\n" + settings +
         "  BEHAVIORS:\n"
         "  - name: unicycle\n"
         "    states: [x, y, theta]\n"
         "    control_commands: [v, w]\n"
         "    DYNAMIC_MAP:\n"
         "      x: 'v*cos(theta)'\n"
         "      y: 'v*sin(theta)'\n"
         "      theta: 'w'\n"
         "  AGENTS:\n" +
         agents;
}

// Evaluates a behaviour's DYNAMIC_MAP at one point, as the engine would.
std::vector<double> derivative(const WorldConfig& world, std::size_t behavior, const std::vector<double>& x,
                               const std::vector<double>& u, double t = 0) {
  const BehaviorConfig& b = world.behaviors.at(behavior);
  std::vector<std::string> variables = b.states;
  variables.insert(variables.end(), b.commands.begin(), b.commands.end());
  variables.push_back("t");
  CompiledExpressions program(b.equations, variables, world.constants);
  std::span<double> block = program.variables();
  std::copy(x.begin(), x.end(), block.begin());
  std::copy(u.begin(), u.end(), block.begin() + static_cast<std::ptrdiff_t>(x.size()));
  block[x.size() + u.size()] = t;
  std::vector<double> out(b.states.size());
  program.evaluate(out);
  return out;
}

void expect_paper_world(const WorldConfig& world) {
  ASSERT_EQ(world.behaviors.size(), 1u);
  const BehaviorConfig& b = world.behaviors[0];
  EXPECT_EQ(b.name, "unicycle");
  EXPECT_EQ(b.states, (std::vector<std::string>{"x", "y", "theta"}));
  EXPECT_EQ(b.commands, (std::vector<std::string>{"v", "w"}));
  EXPECT_EQ(b.equations, (std::vector<std::string>{"v*cos(theta)", "v*sin(theta)", "w"}));
  EXPECT_TRUE(b.dynamics_plugin.empty());

  ASSERT_EQ(world.agents.size(), 1u);
  const AgentConfig& a = world.agents[0];
  EXPECT_EQ(a.name, "Agent1");
  EXPECT_EQ(a.behavior, 0u);
  EXPECT_EQ(a.initial, (std::vector<double>{3, 3, 0}));
  EXPECT_DOUBLE_EQ(a.area.radius, 50);
  EXPECT_EQ(a.area.text, "circle(50)");
  EXPECT_TRUE(a.simulated);
  EXPECT_TRUE(a.controller.empty());
  EXPECT_TRUE(a.parameters.keys().empty());

  // The defaults: nothing else is set in the paper's example.
  EXPECT_DOUBLE_EQ(world.time_step, 0.001);
  EXPECT_EQ(world.integrator, Integrator::euler);
  EXPECT_FALSE(world.duration.has_value());
  EXPECT_EQ(world.control_every, 1u);
  EXPECT_EQ(world.record_every, 1u);
  EXPECT_TRUE(world.constants.empty());
  EXPECT_TRUE(world.warnings.empty()) << world.warnings.front();
}

// ---- the two layouts -----------------------------------------------------------------------

TEST(WorldLoader, LoadsThePaperExampleExactlyAsPrinted) {
  const WorldConfig world = load_world_file(paper_example);
  expect_paper_world(world);
  EXPECT_EQ(world.file, paper_example);
  EXPECT_EQ(world.directory, std::filesystem::absolute(paper_example).parent_path());
  EXPECT_EQ(world.agents[0].where.line, 14);  // "  - agent: Agent1"
  EXPECT_EQ(world.behaviors[0].equation_where[0].line, 9);
  EXPECT_EQ(world.behaviors[0].equation_where[0].column, 9);  // inside the quotes of 'v*cos(theta)'
  const std::vector<double> xdot = derivative(world, 0, {0, 0, M_PI / 2}, {2, 0.5});
  EXPECT_NEAR(xdot[0], 0, 1e-12);
  EXPECT_NEAR(xdot[1], 2, 1e-12);
  EXPECT_NEAR(xdot[2], 0.5, 1e-12);
}

TEST(WorldLoader, ThePaperExampleIsTheFlatLayout) {
  // Parsed strictly, the printed text is a list whose one item holds WORLD (empty) beside
  // BEHAVIORS, DYNAMIC_MAP and AGENTS; the same text with its indentation kept must load.
  expect_paper_world(parse(R"(
- WORLD:

  BEHAVIORS:
  - name: unicycle
    states: [x,y,theta]
    control_commands: [v,w]
  DYNAMIC_MAP:
  - x: 'v*cos(theta)'
    y: 'v*sin(theta)'
    theta: 'w'

  AGENTS:
  - agent: Agent1
    COMMUNICATION_AREA: circle(50)
    INITIAL:
    - x: '3'
      y: '3'
      theta: '0'
    BEHAVIOR: unicycle
    SIMULATED: 1
)"));
}

TEST(WorldLoader, LoadsTheNestedLayout) {
  expect_paper_world(parse(R"(
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
  DYNAMIC_MAP:
  - x: 'v*cos(theta)'
    y: 'v*sin(theta)'
    theta: 'w'
  AGENTS:
  - agent: Agent1
    COMMUNICATION_AREA: circle(50)
    INITIAL:
      x: 3
      y: 3
      theta: 0
    BEHAVIOR: unicycle
    SIMULATED: 1
)"));
}

TEST(WorldLoader, LoadsTheNestedLayoutInsideAListItem) {
  expect_paper_world(parse(R"(
- WORLD:
    BEHAVIORS:
    - name: unicycle
      states: [x, y, theta]
      control_commands: [v, w]
      DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
    AGENTS:
    - {agent: Agent1, COMMUNICATION_AREA: circle(50), INITIAL: {x: 3, y: 3, theta: 0}, BEHAVIOR: unicycle, SIMULATED: 1}
)"));
}

// ---- DYNAMIC_MAP and INITIAL spellings ----------------------------------------------------

TEST(WorldLoader, DynamicMapInsideTheBehaviourAsAMapping) {
  const WorldConfig world = parse(unicycle_world(R"(
  - agent: a
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
)"));
  EXPECT_EQ(world.behaviors[0].equations, (std::vector<std::string>{"v*cos(theta)", "v*sin(theta)", "w"}));
  EXPECT_EQ(world.behaviors[0].equation_where[2].line, 9);
  EXPECT_EQ(world.behaviors[0].equation_where[2].column, 15);
}

TEST(WorldLoader, DynamicMapInsideTheBehaviourAsAOneItemList) {
  const WorldConfig world = parse(R"(
WORLD:
  BEHAVIORS:
  - name: integrator
    states: [p, q]
    control_commands: [u]
    DYNAMIC_MAP:
    - q: 'u'
      p: q
  AGENTS:
  - agent: a
    BEHAVIOR: integrator
    INITIAL: {p: 1, q: 2}
)");
  // Equations are aligned with the states, whatever order the map gives them in.
  EXPECT_EQ(world.behaviors[0].equations, (std::vector<std::string>{"q", "u"}));
  EXPECT_EQ(derivative(world, 0, {1, 2}, {5}), (std::vector<double>{2, 5}));
}

TEST(WorldLoader, WorldDynamicMapIsAlignedWithBehaviours) {
  const WorldConfig world = parse(R"(
WORLD:
  BEHAVIORS:
  - name: first
    states: [x]
    control_commands: [u]
  - name: second
    states: [x]
    dynamics: unicycle
  - name: third
    states: [z]
  DYNAMIC_MAP:
  - x: 'u'
  - ~
  - z: '-z'
  AGENTS:
  - {agent: a, BEHAVIOR: third, INITIAL: {z: 1}}
)");
  ASSERT_EQ(world.behaviors.size(), 3u);
  EXPECT_EQ(world.behaviors[0].equations, (std::vector<std::string>{"u"}));
  EXPECT_EQ(world.behaviors[1].dynamics_plugin, "unicycle");
  EXPECT_EQ(world.behaviors[2].equations, (std::vector<std::string>{"-z"}));
  EXPECT_EQ(world.agents[0].behavior, 2u);
  EXPECT_EQ(world.all_state_names(), (std::vector<std::string>{"z"}));  // of the behaviours in use
}

TEST(WorldLoader, InitialAsAMappingAndAsAOneItemList) {
  const WorldConfig world = parse(unicycle_world(R"(
  - agent: mapping
    BEHAVIOR: unicycle
    INITIAL:
      theta: 0.5
      x: 1
      y: -2
  - agent: list
    BEHAVIOR: unicycle
    INITIAL:
    - x: '1'
      y: '-2'
      theta: '0.5'
)"));
  ASSERT_EQ(world.agents.size(), 2u);
  EXPECT_EQ(world.agents[0].initial, (std::vector<double>{1, -2, 0.5}));
  EXPECT_EQ(world.agents[1].initial, (std::vector<double>{1, -2, 0.5}));
}

TEST(WorldLoader, InitialMayUseTheStatesGivenBeforeIt) {
  const WorldConfig world = parse(unicycle_world(R"(
  - agent: a
    BEHAVIOR: unicycle
    INITIAL:
      x: 3
      y: '-4'
      theta: 'atan2(-y, -x)'
)"));
  EXPECT_DOUBLE_EQ(world.agents[0].initial[2], std::atan2(4.0, -3.0));
}

TEST(WorldLoader, ExpressionsHaveTheExtraFunctionsAndPi) {
  const WorldConfig world = parse(unicycle_world(R"(
  - agent: a
    BEHAVIOR: unicycle
    INITIAL:
      x: 'hypot(3, 4) + fmod(7, 4) + floor(1.5) + ceil(1.5)'
      y: 'wrap(3*pi/2)'
      theta: 'atan2(1, 1)'
)"));
  EXPECT_DOUBLE_EQ(world.agents[0].initial[0], 5 + 3 + 1 + 2);
  EXPECT_NEAR(world.agents[0].initial[1], -M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(world.agents[0].initial[2], M_PI / 4);
}

// ---- world variables ----------------------------------------------------------------------

TEST(WorldLoader, WorldVariablesAreUsableInDynamicsAndInitial) {
  const WorldConfig world = parse(R"(
WORLD:
  R: 20
  HALF: 'R/2'
  gain: '2*HALF + 1'
  arena: open field
  corners: [[0, 0], [10, 10]]
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'gain*v*cos(theta)'
      y: 'v*sin(theta) + HALF'
      theta: 'w*t'
  AGENTS:
  - agent: a
    BEHAVIOR: unicycle
    INITIAL: {x: 'R', y: 'HALF - 1', theta: 'pi/R'}
    COMMUNICATION_AREA: circle(R*2)
)");
  EXPECT_TRUE(world.warnings.empty()) << world.warnings.front();
  ASSERT_EQ(world.constants.size(), 3u);
  EXPECT_EQ(world.constants[0], (std::pair<std::string, double>{"R", 20}));
  EXPECT_EQ(world.constants[1], (std::pair<std::string, double>{"HALF", 10}));
  EXPECT_EQ(world.constants[2], (std::pair<std::string, double>{"gain", 21}));
  EXPECT_EQ(world.agents[0].initial, (std::vector<double>{20, 9, M_PI / 20}));
  EXPECT_DOUBLE_EQ(world.agents[0].area.radius, 40);
  const std::vector<double> xdot = derivative(world, 0, {0, 0, 0}, {1, 3}, 2);
  EXPECT_DOUBLE_EQ(xdot[0], 21);
  EXPECT_DOUBLE_EQ(xdot[1], 10);
  EXPECT_DOUBLE_EQ(xdot[2], 6);

  // Plugins read every world variable, typed.
  EXPECT_EQ(world.world.get<double>("HALF"), 10);
  EXPECT_EQ(world.world.get<std::string>("HALF"), "R/2");
  EXPECT_EQ(world.world.get<std::string>("arena"), "open field");
  const auto corners = world.world.get<std::vector<std::array<double, 2>>>("corners");
  ASSERT_EQ(corners.size(), 2u);
  EXPECT_EQ(corners[1], (std::array<double, 2>{10, 10}));
  EXPECT_FALSE(world.world.contains("TIME_STEP"));
  EXPECT_FALSE(world.world.contains("BEHAVIORS"));
}

TEST(WorldLoader, SettingsMayUseWorldVariables) {
  const WorldConfig world = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n",
                                                 "  dt: 0.01\n  TIME_STEP: dt\n  CONTROL_PERIOD: '10*dt'\n"));
  EXPECT_DOUBLE_EQ(world.time_step, 0.01);
  EXPECT_EQ(world.control_every, 10u);
}

TEST(WorldLoader, AnUnevaluableWorldExpressionIsKeptAsTextWithAWarning) {
  const WorldConfig world = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n",
                                                 "  B: 'A*2'\n  A: 3\n"));
  ASSERT_EQ(world.warnings.size(), 1u);
  EXPECT_EQ(world.warnings[0],
            "test.yaml:2:7: warning: world variable 'B' ('A*2') is not a number and is kept as text: unknown name 'A' "
            "(no world variables are defined above it)");
  EXPECT_EQ(world.world.get<std::string>("B"), "A*2");
  EXPECT_THROW(world.world.get<double>("B"), ParameterError);
}

// ---- COUNT, i and rand ---------------------------------------------------------------------

TEST(WorldLoader, CountReplicatesAnAgentWithItsIndex) {
  const WorldConfig world = parse(unicycle_world(R"(
  - agent: solo
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
  - agent: robot
    COUNT: N
    BEHAVIOR: unicycle
    INITIAL:
      x: '2*i'
      y: 'R*sin(2*pi*i/N)'
      theta: 0
    slot: 'i + 10'
    goal: ['-2*i', 'i^2']
    label: robot
)",
                                                 "  N: 4\n  R: 5\n"));
  ASSERT_EQ(world.agents.size(), 5u);
  EXPECT_EQ(world.agents[0].name, "solo");
  for (int i = 0; i < 4; ++i) {
    const AgentConfig& a = world.agents[static_cast<std::size_t>(i) + 1];
    EXPECT_EQ(a.name, "robot_" + std::to_string(i));
    EXPECT_EQ(a.behavior, 0u);
    EXPECT_DOUBLE_EQ(a.initial[0], 2 * i);
    EXPECT_NEAR(a.initial[1], 5 * std::sin(2 * M_PI * i / 4), 1e-12);
    EXPECT_EQ(a.parameters.get<int>("slot"), i + 10);
    EXPECT_EQ(a.parameters.get<std::vector<double>>("goal"), (std::vector<double>{-2.0 * i, 1.0 * i * i}));
    EXPECT_EQ(a.parameters.get<std::string>("label"), "robot");
    EXPECT_FALSE(a.parameters.contains("COUNT"));
    EXPECT_EQ(a.parameters.owner(), "agent '" + a.name + "'");
  }
  // Each agent gets its own control-law seed.
  EXPECT_NE(world.agents[1].seed, world.agents[2].seed);
}

TEST(WorldLoader, CountOfOneStillNumbersTheAgent) {
  const WorldConfig world = parse(unicycle_world("  - {agent: r, COUNT: 1, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n"));
  ASSERT_EQ(world.agents.size(), 1u);
  EXPECT_EQ(world.agents[0].name, "r_0");
}

const std::string random_agents = R"(
  - agent: robot
    COUNT: 3
    BEHAVIOR: unicycle
    INITIAL:
      x: 'rand(-10, 10)'
      y: 'rand(0, 1) + 100'
      theta: 'rand(-pi, pi)'
    offset: 'rand(5, 6)'
)";

std::vector<double> draws(const WorldConfig& world) {
  std::vector<double> out;
  for (const AgentConfig& a : world.agents) {
    out.insert(out.end(), a.initial.begin(), a.initial.end());
    out.push_back(a.parameters.get<double>("offset"));
  }
  return out;
}

TEST(WorldLoader, RandIsReproducibleForTheSameSeed) {
  const WorldConfig first = parse(unicycle_world(random_agents, "  SEED: 7\n"));
  const WorldConfig second = parse(unicycle_world(random_agents, "  SEED: 7\n"));
  EXPECT_EQ(first.seed, 7u);
  EXPECT_EQ(draws(first), draws(second));
  for (const AgentConfig& a : first.agents) {
    EXPECT_GE(a.initial[0], -10);
    EXPECT_LT(a.initial[0], 10);
    EXPECT_GE(a.initial[1], 100);
    EXPECT_LT(a.initial[1], 101);
    EXPECT_GE(a.initial[2], -M_PI);
    EXPECT_LT(a.initial[2], M_PI);
    EXPECT_GE(a.parameters.get<double>("offset"), 5);
    EXPECT_LT(a.parameters.get<double>("offset"), 6);
  }
  // Agents draw from streams of their own.
  EXPECT_NE(first.agents[0].initial[0], first.agents[1].initial[0]);
  EXPECT_NE(first.agents[1].initial[0], first.agents[2].initial[0]);
}

TEST(WorldLoader, RandDiffersForAnotherSeed) {
  const WorldConfig seven = parse(unicycle_world(random_agents, "  SEED: 7\n"));
  const WorldConfig eight = parse(unicycle_world(random_agents, "  SEED: 8\n"));
  const std::vector<double> a = draws(seven);
  const std::vector<double> b = draws(eight);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NE(a[k], b[k]) << "draw " << k;
  EXPECT_NE(seven.agents[0].seed, eight.agents[0].seed);
}

TEST(WorldLoader, TheSeedOverrideReplacesSeed) {
  const WorldConfig file_seed = parse(unicycle_world(random_agents, "  SEED: 7\n"));
  const WorldConfig overridden = parse(unicycle_world(random_agents, "  SEED: 7\n"), LoadOverrides{8});
  const WorldConfig eight = parse(unicycle_world(random_agents, "  SEED: 8\n"));
  const WorldConfig no_seed = parse(unicycle_world(random_agents), LoadOverrides{8});
  EXPECT_EQ(overridden.seed, 8u);
  EXPECT_NE(draws(overridden), draws(file_seed));
  EXPECT_EQ(draws(overridden), draws(eight));
  EXPECT_EQ(draws(no_seed), draws(eight));
  EXPECT_EQ(overridden.agents[1].seed, eight.agents[1].seed);
}

TEST(WorldLoader, RandIsUnknownInTheDynamics) {
  EXPECT_EQ(error_of(R"(
WORLD:
  BEHAVIORS:
  - name: noisy
    states: [x]
    DYNAMIC_MAP: {x: '-x + rand(0, 1)'}
  AGENTS:
  - {agent: a, BEHAVIOR: noisy, INITIAL: {x: 0}}
)"),
            "test.yaml:6:28: behaviour 'noisy', dynamic of 'x' ('-x + rand(0, 1)'): rand(a, b) may only be used in INITIAL and "
            "in agent parameters");
}

// ---- typed parameters ----------------------------------------------------------------------

const std::string parameter_world = unicycle_world(R"(
  - agent: a
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    INITIAL: {x: 0, y: 0, theta: 0}
    goal: [4, '2*R']
    gain: 1.5
    steps: 12
    mode: fast
    enabled: true
    quiet: no
    weights: [1, 2, 3]
    limits: {v: 1, w: '2*pi'}
    waypoints:
    - [0, 0]
    - [1, 2]
    nothing:
)",
                                                   "  R: 3\n");

TEST(WorldLoader, ParametersAreTypedValues) {
  const WorldConfig world = parse(parameter_world);
  const AgentConfig& a = world.agents[0];
  EXPECT_EQ(a.controller, "go_to_goal");
  EXPECT_EQ(a.controller_where.line, 15);
  EXPECT_EQ(a.controller_where.column, 17);
  const Parameters& p = a.parameters;
  EXPECT_EQ(p.keys(), (std::vector<std::string>{"goal", "gain", "steps", "mode", "enabled", "quiet", "weights", "limits",
                                                "waypoints", "nothing"}));
  EXPECT_EQ((p.get<std::array<double, 2>>("goal")), (std::array<double, 2>{4, 6}));
  EXPECT_DOUBLE_EQ(p.get<double>("gain"), 1.5);
  EXPECT_EQ(p.get<int>("steps"), 12);
  EXPECT_EQ(p.get<unsigned>("steps"), 12u);
  EXPECT_EQ(p.get<std::string>("mode"), "fast");
  EXPECT_TRUE(p.get<bool>("enabled"));
  EXPECT_FALSE(p.get<bool>("quiet"));
  EXPECT_EQ(p.get<std::vector<int>>("weights"), (std::vector<int>{1, 2, 3}));
  const Value& limits = p.find("limits")->at("w");
  EXPECT_DOUBLE_EQ(limits.as_number(), 2 * M_PI);
  EXPECT_TRUE(p.find("limits")->is_map());
  EXPECT_EQ(p.find("limits")->as_map().size(), 2u);
  const auto waypoints = p.get<std::vector<std::array<double, 2>>>("waypoints");
  ASSERT_EQ(waypoints.size(), 2u);
  EXPECT_EQ(waypoints[1], (std::array<double, 2>{1, 2}));
  EXPECT_TRUE(p.find("nothing")->is_null());
  EXPECT_DOUBLE_EQ(p.get<double>("absent", 0.25), 0.25);
  EXPECT_EQ(p.find("mode")->where(), "test.yaml:20:11");
}

// The ParameterError's message, or a note that there was none.
template <class T>
std::string parameter_error(const Parameters& p, const std::string& key) {
  try {
    p.get<T>(key);
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(WorldLoader, AWrongParameterTypeNamesItsPlace) {
  const Parameters p = parse(parameter_world).agents[0].parameters;
  EXPECT_EQ(parameter_error<double>(p, "mode"), "test.yaml:20:11: expected a number, got 'fast' (unknown name 'fast' (defined here: R, i))");
  EXPECT_EQ((parameter_error<std::array<double, 3>>(p, "goal")), "test.yaml:17:11: expected a list of 3 items, got 2");
  EXPECT_EQ(parameter_error<int>(p, "gain"), "test.yaml:18:11: expected a whole number, got '1.5'");
  EXPECT_EQ(parameter_error<bool>(p, "steps"), "test.yaml:19:12: expected true or false, got '12'");
  EXPECT_EQ(parameter_error<std::vector<double>>(p, "mode").substr(0, 17), "test.yaml:20:11: ");
  EXPECT_EQ(parameter_error<std::string>(p, "weights").substr(0, 17), "test.yaml:23:14: ");
  EXPECT_EQ(parameter_error<double>(p, "nothing").substr(0, 17), "test.yaml:28:5: e");  // an empty value: at its key
  EXPECT_EQ(parameter_error<double>(p, "absent"), "test.yaml:13:5: agent 'a': missing parameter 'absent'");
}

// ---- settings ------------------------------------------------------------------------------

TEST(WorldLoader, ReadsTheSimulationSettings) {
  const WorldConfig world = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n",
                                                 "  TIME_STEP: 0.01\n"
                                                 "  INTEGRATOR: rk4\n"
                                                 "  SEED: 123456789012\n"
                                                 "  DURATION: 12.5\n"
                                                 "  CONTROL_PERIOD: 0.05\n"
                                                 "  RECORD_PERIOD: 0.1\n"));
  EXPECT_DOUBLE_EQ(world.time_step, 0.01);
  EXPECT_EQ(world.integrator, Integrator::rk4);
  EXPECT_EQ(world.seed, 123456789012u);
  ASSERT_TRUE(world.duration.has_value());
  EXPECT_DOUBLE_EQ(*world.duration, 12.5);
  EXPECT_EQ(world.control_every, 5u);
  EXPECT_EQ(world.record_every, 10u);
  EXPECT_DOUBLE_EQ(world.control_period(), 0.05);
  EXPECT_EQ(world.steps_for(12.5), 1250u);
  EXPECT_TRUE(world.constants.empty());  // settings are not world variables
  EXPECT_TRUE(world.warnings.empty());
}

TEST(WorldLoader, RecordPeriodDefaultsToTheControlPeriod) {
  const WorldConfig world = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n",
                                                 "  TIME_STEP: 0.001\n  INTEGRATOR: euler\n  CONTROL_PERIOD: 0.02\n"));
  EXPECT_EQ(world.integrator, Integrator::euler);
  EXPECT_EQ(world.control_every, 20u);
  EXPECT_EQ(world.record_every, 20u);
  EXPECT_EQ(world.seed, 0u);
}

TEST(WorldLoader, PeriodsThatAreWholeMultiplesDespiteRounding) {
  const WorldConfig world = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n",
                                                 "  TIME_STEP: 0.1\n  CONTROL_PERIOD: 0.3\n  RECORD_PERIOD: 0.7\n"));
  EXPECT_EQ(world.control_every, 3u);
  EXPECT_EQ(world.record_every, 7u);
}

// ---- agents' other keys --------------------------------------------------------------------

TEST(WorldLoader, AgentDefaults) {
  const WorldConfig world = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n"));
  const AgentConfig& a = world.agents[0];
  EXPECT_TRUE(a.simulated);
  EXPECT_TRUE(std::isinf(a.area.radius));
  EXPECT_TRUE(a.area.text.empty());
  EXPECT_TRUE(a.controller.empty());
}

TEST(WorldLoader, ProcessAndFailurePolicy) {
  const WorldConfig defaults = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n"));
  EXPECT_FALSE(defaults.agents[0].process);
  EXPECT_EQ(defaults.on_agent_failure, "stop");
  const WorldConfig world = parse(unicycle_world(R"(
  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}
  - {agent: b, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}, PROCESS: thread}
)",
                                                 "  PROCESS: process\n  ON_AGENT_FAILURE: freeze\n"));
  EXPECT_TRUE(world.agents[0].process);
  EXPECT_FALSE(world.agents[1].process);
  EXPECT_EQ(world.on_agent_failure, "freeze");
  EXPECT_FALSE(world.agents[0].parameters.contains("PROCESS"));
}

TEST(WorldLoader, SimulatedAcceptsOneAndTrue) {
  const WorldConfig world = parse(unicycle_world(R"(
  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}, SIMULATED: 1}
  - {agent: b, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}, SIMULATED: true}
)"));
  EXPECT_TRUE(world.agents[0].simulated);
  EXPECT_TRUE(world.agents[1].simulated);
}

TEST(WorldLoader, ARealAgentHasItsAddressAndRobot) {
  const WorldConfig world = parse(unicycle_world(
      "  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}, SIMULATED: 0, ADDRESS: '10.0.0.7:7460',\n"
      "     ROBOT: {serial: /dev/ttyACM0, baud: 57600}}\n"
      "  - {agent: b, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n"));
  EXPECT_FALSE(world.agents[0].simulated);
  EXPECT_EQ(world.agents[0].address, "10.0.0.7:7460");
  ASSERT_TRUE(world.agents[0].robot.has_value());
  EXPECT_EQ(world.agents[0].robot->get<std::string>("serial"), "/dev/ttyACM0");
  EXPECT_EQ(world.agents[0].robot->get<unsigned>("baud"), 57600u);
  EXPECT_TRUE(world.agents[1].simulated);
  EXPECT_FALSE(world.agents[1].robot.has_value());
  EXPECT_DOUBLE_EQ(world.state_timeout, 0.5);
}

TEST(WorldLoader, ADynamicsPluginInsteadOfAMap) {
  const WorldConfig world = parse(R"(
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    dynamics: unicycle
  AGENTS:
  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}
)");
  const BehaviorConfig& b = world.behaviors[0];
  EXPECT_EQ(b.dynamics_plugin, "unicycle");
  EXPECT_TRUE(b.equations.empty());
  EXPECT_EQ(b.dynamics_where.line, 7);
  EXPECT_EQ(b.dynamics_where.column, 15);
  EXPECT_TRUE(world.warnings.empty());
}

// ---- warnings ------------------------------------------------------------------------------

TEST(WorldLoader, AMisspeltWorldKeyWarnsWithDidYouMean) {
  const WorldConfig world = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}\n",
                                                 "  TIME_STPE: 0.01\n"));
  ASSERT_EQ(world.warnings.size(), 1u);
  EXPECT_EQ(world.warnings[0], "test.yaml:2:3: warning: unknown key 'TIME_STPE' taken as a world variable; did you mean 'TIME_STEP'?");
  EXPECT_DOUBLE_EQ(world.time_step, 0.001);  // not taken as the time step
  EXPECT_EQ(world.world.get<double>("TIME_STPE"), 0.01);
}

TEST(WorldLoader, AMisspeltAgentKeyWarnsWithDidYouMean) {
  const WorldConfig world = parse(unicycle_world(R"(
  - agent: a
    BEHAVIOR: unicycle
    CONTROLER: go_to_goal
    INITIAL: {x: 0, y: 0, theta: 0}
    gain: 2
)"));
  ASSERT_EQ(world.warnings.size(), 1u);
  EXPECT_EQ(world.warnings[0],
            "test.yaml:14:5: warning: unknown key 'CONTROLER' taken as a parameter of agent 'a'; did you mean 'CONTROLLER'?");
  EXPECT_TRUE(world.agents[0].controller.empty());
  EXPECT_TRUE(world.agents[0].parameters.contains("CONTROLER"));
}

TEST(WorldLoader, AMisspeltRequiredAgentKeyIsNamedInTheError) {
  EXPECT_EQ(error_of(unicycle_world(R"(
  - agent: Agent1
    BEHAVOIR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
)")),
            "test.yaml:12:5: agent 'Agent1': missing BEHAVIOR (one of: unicycle); did you mean 'BEHAVIOR' for 'BEHAVOIR' at "
            "13:5?");
}

TEST(WorldLoader, AnUnknownBehaviourKeyWarns) {
  const WorldConfig world = parse(R"(
WORLD:
  BEHAVIORS:
  - name: b
    states: [x]
    control_comands: [u]
    DYNAMIC_MAP: {x: '1'}
  AGENTS:
  - {agent: a, BEHAVIOR: b, INITIAL: {x: 0}}
)");
  ASSERT_EQ(world.warnings.size(), 1u);
  EXPECT_EQ(world.warnings[0],
            "test.yaml:6:5: warning: unknown key 'control_comands' in behaviour ignored; did you mean 'control_commands'?");
}

TEST(WorldLoader, ALegitimateParameterDoesNotWarn) {
  const WorldConfig world = parse(unicycle_world("  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}, goal: [1, 2], v_max: 1}\n",
                                                 "  R: 20\n  N: 30\n"));
  EXPECT_TRUE(world.warnings.empty()) << world.warnings.front();
}

// ---- columns inside expressions -----------------------------------------------------------

TEST(WorldLoader, ExpressionColumnsCountQuotesAndEscapes) {
  const auto error_for = [](const std::string& x_dynamic) {
    return error_of("WORLD:\n  BEHAVIORS:\n  - name: b\n    states: [x]\n    DYNAMIC_MAP:\n      x: " + x_dynamic +
                    "\n  AGENTS:\n  - {agent: a, BEHAVIOR: b, INITIAL: {x: 0}}\n");
  };
  const std::string tail = "'): unknown name 'qq' (the dynamics may use the state x and the time t)";
  EXPECT_EQ(error_for("1 + qq"), "test.yaml:6:14: behaviour 'b', dynamic of 'x' ('1 + qq" + tail);
  EXPECT_EQ(error_for("'1 + qq'"), "test.yaml:6:15: behaviour 'b', dynamic of 'x' ('1 + qq" + tail);
  EXPECT_EQ(error_for("\"1 + qq\""), "test.yaml:6:15: behaviour 'b', dynamic of 'x' ('1 + qq" + tail);
  EXPECT_EQ(error_for("'x*''a''+qq'"), "test.yaml:6:13: behaviour 'b', dynamic of 'x' ('x*'a'+qq'): unexpected token \"'a'+qq \"");
  EXPECT_EQ(error_for("!!str 1 + qq"), "test.yaml:6:20: behaviour 'b', dynamic of 'x' ('1 + qq" + tail);
  EXPECT_EQ(error_for(">-\n        1 +\n        qq"), "test.yaml:8:9: behaviour 'b', dynamic of 'x' ('1 + qq" + tail);
}

}  // namespace

// ---- the user documentation -----------------------------------------------------------------

namespace {

// The YAML blocks of docs/config.md that follow `heading`, in order.
std::vector<std::string> yaml_blocks_after(const std::string& heading) {
  std::ifstream in(data_dir + "/../docs/config.md");
  std::vector<std::string> blocks;
  bool after = false, inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("## ")) after = line == heading;
    if (!after) continue;
    if (!inside && line == "```yaml") {
      inside = true;
      blocks.emplace_back();
    } else if (inside && line == "```") {
      inside = false;
    } else if (inside) {
      blocks.back() += line + "\n";
    }
  }
  return blocks;
}

TEST(ConfigDocumentation, TheCompleteExampleLoads) {
  const std::vector<std::string> blocks = yaml_blocks_after("## A complete example");
  ASSERT_EQ(blocks.size(), 1u);
  const WorldConfig world = parse(blocks[0]);
  EXPECT_TRUE(world.warnings.empty()) << world.warnings.front();
  EXPECT_EQ(world.integrator, Integrator::rk4);
  EXPECT_EQ(world.seed, 42u);
  EXPECT_EQ(world.control_every, 10u);
  EXPECT_EQ(world.record_every, 100u);
  ASSERT_EQ(world.behaviors.size(), 2u);
  EXPECT_EQ(world.behaviors[1].dynamics_plugin, "unicycle");
  ASSERT_EQ(world.agents.size(), 13u);
  EXPECT_EQ(world.agents[11].name, "robot_11");
  EXPECT_EQ(world.agents[12].name, "observer");
  EXPECT_EQ(world.agents[0].controller, "go_to_goal");
  EXPECT_DOUBLE_EQ(world.agents[0].area.radius, 7.5);
  const auto goal = world.agents[3].parameters.get<std::array<double, 2>>("goal");  // i = 3: a quarter turn
  EXPECT_NEAR(goal[0], 0, 1e-12);
  EXPECT_NEAR(goal[1], -15, 1e-12);
  EXPECT_EQ(world.world.get<std::string>("arena"), "circle of 15 m");
}

TEST(ConfigDocumentation, TheLayoutExamplesLoadToTheSameWorld) {
  const std::vector<std::string> blocks = yaml_blocks_after("## The two layouts");
  ASSERT_EQ(blocks.size(), 2u);
  std::ifstream paper(paper_example);
  const std::string printed((std::istreambuf_iterator<char>(paper)), std::istreambuf_iterator<char>());
  EXPECT_NE(printed.find(blocks[0]), std::string::npos) << "the doc's first block is not the paper's example";
  for (const std::string& block : blocks) expect_paper_world(parse(block));
}

}  // namespace
