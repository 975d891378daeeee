// The corpus of bad configs in tests/configs/bad: one file per error, each starting with
//   # expect: <line>:<column>: <message>
// (or "# expect-substring: <text>"), the message that must follow "<file>:" in the error.
// Every file is loaded with load_world_file (one test each) and run through the real
// `ascari-server FILE --check`, which must exit with status 2 and print the same message as
// the first line of its standard error.
#include "process.hpp"
#include "world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace ascari;

namespace {

const std::filesystem::path corpus_dir = std::filesystem::path(ASCARI_TEST_DATA_DIR) / "configs" / "bad";
const std::string server = std::string(ASCARI_BIN_DIR) + "/ascari-server";

std::vector<std::filesystem::path> corpus() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(corpus_dir))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

struct Expectation {
  bool exact = true;
  std::string text;  // after "<file>:"
};

// The expectation in the file's first line; throws when there is none.
Expectation expectation_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string first;
  std::getline(in, first);
  for (const auto& [prefix, exact] : {std::pair{"# expect: ", true}, std::pair{"# expect-substring: ", false}})
    if (first.starts_with(prefix)) return {exact, first.substr(std::string(prefix).size())};
  throw std::runtime_error(file.string() + ": the first line must be '# expect: <line>:<column>: <message>'");
}

void expect_message(const std::string& message, const std::filesystem::path& file, const Expectation& expected) {
  const std::string prefix = file.string() + ":";
  ASSERT_TRUE(message.starts_with(prefix)) << "the message does not start with the file name:\n  " << message;
  const std::string rest = message.substr(prefix.size());
  if (expected.exact)
    EXPECT_EQ(rest, expected.text);
  else
    EXPECT_NE(rest.find(expected.text), std::string::npos) << "message: " << rest << "\nexpected to contain: " << expected.text;
}

std::string test_name(const testing::TestParamInfo<std::filesystem::path>& info) {
  std::string name = info.param.stem().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

class BadConfig : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(BadConfig, IsRefusedWithItsExpectedMessage) {
  const std::filesystem::path& file = GetParam();
  const Expectation expected = expectation_of(file);
  try {
    const WorldConfig world = load_world_file(file);
    ADD_FAILURE() << file << " loaded without an error (" << world.agents.size() << " agents)";
  } catch (const ConfigError& e) {
    expect_message(e.what(), file, expected);
    EXPECT_GT(e.where().line, 0) << "the error has no line";
    EXPECT_GT(e.where().column, 0) << "the error has no column";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than a ConfigError: " << e.what();
  }
}

TEST_P(BadConfig, MakesTheServerExitWithStatus2) {
  const std::filesystem::path& file = GetParam();
  const Expectation expected = expectation_of(file);
  const test::ProcessResult result = test::run({server, file.string(), "--check"}, std::chrono::seconds(30));
  ASSERT_FALSE(result.timed_out);
  EXPECT_EQ(result.signal, 0) << "killed by a signal";
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_EQ(result.err.find("terminate called"), std::string::npos) << result.err;
  EXPECT_EQ(result.out, "");
  const std::string first_line = result.err.substr(0, result.err.find('\n'));
  expect_message(first_line, file, expected);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadConfig, testing::ValuesIn(corpus()), test_name);

TEST(BadConfigCorpus, HasAFileForEachError) {
  const std::vector<std::filesystem::path> files = corpus();
  EXPECT_GE(files.size(), 30u);
  for (const auto& file : files) {
    EXPECT_NO_THROW(expectation_of(file));
    std::ifstream in(file);
    std::string first;
    std::getline(in, first);
    EXPECT_FALSE(first.ends_with(" ?")) << file << ": the expected message is not filled in";
  }
}

// The good configs pass the same check, so that status 2 above means "bad input" only.
TEST(BadConfigCorpus, TheServerAcceptsTheGoodConfigs) {
  for (const char* good : {"/../configs/paper-example.yaml", "/../configs/demo.yaml"}) {
    const std::string file = std::string(ASCARI_TEST_DATA_DIR) + good;
    const test::ProcessResult result = test::run({server, file, "--check"}, std::chrono::seconds(30));
    EXPECT_EQ(result.exit_code, 0) << file << "\n" << result.err;
    EXPECT_EQ(result.err, "") << file;
  }
}

}  // namespace
