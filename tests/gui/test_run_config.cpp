// Which agents take part: a config's entries as the file lists them, and the config written for
// a subset, which the server and the agent processes both read.
#include "live_server.hpp"
#include "run_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace ascari;
using namespace ascari::test;

namespace {
const char* const three_entries = R"(
WORLD:
  N: 5
  BEHAVIORS:
  - name: u
    states: [x, y]
    DYNAMIC_MAP: {x: '1', y: '0'}
  AGENTS:
  - agent: lead
    BEHAVIOR: u
    INITIAL: {x: 0, y: 0}
  - agent: r
    COUNT: N
    BEHAVIOR: u
    INITIAL: {x: 'i', y: 'rand(0, 1)'}
  - agent: solo
    COUNT: 1
    BEHAVIOR: u
    INITIAL: {x: 9, y: 9}
)";
}  // namespace

TEST(RunConfig, EntriesAsTheFileListsThem) {
  const gui::RunConfig c(write_config("entries.yaml", three_entries));
  ASSERT_EQ(c.entries().size(), 3u);
  EXPECT_EQ(c.entries()[0].name, "lead");
  EXPECT_FALSE(c.entries()[0].replicated);
  EXPECT_EQ(c.entries()[1].name, "r");
  EXPECT_TRUE(c.entries()[1].replicated);
  EXPECT_EQ(c.entries()[1].first, 1u);
  EXPECT_EQ(c.entries()[1].count, 5u);
  EXPECT_EQ(c.entries()[2].name, "solo");  // COUNT: 1 makes solo_0
  EXPECT_TRUE(c.entries()[2].replicated);
  EXPECT_EQ(c.entries()[2].count, 1u);
}

TEST(RunConfig, ASubsetIsACopyBesideTheConfig) {
  const std::string path = write_config("subset.yaml", three_entries);
  const gui::RunConfig c(path);
  EXPECT_EQ(c.selection_file({1, 5, 1}), path);  // everyone: the file itself
  const std::string copy = c.selection_file({0, 2, 1});
  EXPECT_EQ(std::filesystem::path(copy).parent_path(), std::filesystem::path(path).parent_path());
  const WorldConfig chosen = load_world_file(copy);
  ASSERT_EQ(chosen.agents.size(), 3u);
  EXPECT_EQ(chosen.agents[0].name, "r_0");
  EXPECT_EQ(chosen.agents[1].name, "r_1");
  EXPECT_EQ(chosen.agents[2].name, "solo_0");
  // The agents that take part start where they would in the whole world.
  const WorldConfig whole = load_world_file(path);
  EXPECT_EQ(chosen.agents[1].initial, whole.agents[2].initial);
  EXPECT_THROW(c.selection_file({0, 0, 0}), std::runtime_error);
}

TEST(RunConfig, ThePapersLayoutToo) {
  const gui::RunConfig c(ASCARI_TEST_DATA_DIR "/../configs/paper-example.yaml");
  ASSERT_EQ(c.entries().size(), 1u);
  EXPECT_EQ(c.entries()[0].name, "Agent1");
  EXPECT_THROW(gui::RunConfig("/nonexistent/world.yaml"), ConfigError);
}
