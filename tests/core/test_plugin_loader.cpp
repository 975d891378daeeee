#include "plugin_loader.hpp"

#include <ascari/control_law.hpp>
#include <ascari/dynamics.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

using namespace ascari;

namespace {
PluginLoader loader() { return PluginLoader({ASCARI_TEST_PLUGIN_DIR, ASCARI_PLUGIN_DIR}); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const PluginError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(PluginLoader, LoadsABundledPluginByName) {
  PluginLoader plugins = loader();
  auto law = plugins.create<ControlLaw>("go_to_goal");
  ASSERT_NE(law, nullptr);
  auto library = plugins.open("go_to_goal", PluginKind::control_law);
  EXPECT_EQ(library->description().name, "go_to_goal");
  EXPECT_FALSE(library->description().parameters.empty());
}

TEST(PluginLoader, LoadsByPathRelativeToTheFirstFolder) {
  PluginLoader plugins({ASCARI_PLUGIN_DIR});
  EXPECT_NE(plugins.create<Dynamics>("./unicycle.so"), nullptr);
  EXPECT_NE(plugins.create<Dynamics>(std::string(ASCARI_PLUGIN_DIR) + "/unicycle.so"), nullptr);
}

TEST(PluginLoader, KeepsTheLibraryWhileObjectsLive) {
  PluginObject<ControlLaw> law = [] {
    PluginLoader plugins = loader();
    return plugins.create<ControlLaw>("counting_law");
  }();  // the loader is gone; the object's deleter still holds the library
  law->reset();
  law.reset();
}

TEST(PluginLoader, MissingPluginListsWhatWasTriedAndWhatExists) {
  PluginLoader plugins = loader();
  const std::string e = error_of([&] { plugins.create<ControlLaw>("go_to_gaol"); });
  EXPECT_NE(e.find("no control law plugin 'go_to_gaol'; tried: " ASCARI_TEST_PLUGIN_DIR "/go_to_gaol.so"), std::string::npos) << e;
  EXPECT_NE(e.find("available:"), std::string::npos) << e;
  EXPECT_NE(e.find("go_to_goal"), std::string::npos) << e;
}

TEST(PluginLoader, RefusesALibraryWithoutTheEntryPoint) {
  PluginLoader plugins = loader();
  const std::string e = error_of([&] { plugins.create<ControlLaw>("no_entry"); });
  EXPECT_NE(e.find("not an ASCARI plugin"), std::string::npos) << e;
  EXPECT_NE(e.find("ascari_plugin_entry"), std::string::npos) << e;
}

TEST(PluginLoader, RefusesAnAbiMismatch) {
  PluginLoader plugins = loader();
  const std::string e = error_of([&] { plugins.create<ControlLaw>("wrong_abi"); });
  const unsigned abi = ASCARI_PLUGIN_ABI_VERSION;
  EXPECT_NE(e.find("was built for plugin ABI " + std::to_string(abi + 1000) + ", this ASCARI has ABI " + std::to_string(abi) + ": rebuild it"),
            std::string::npos)
      << e;
}

TEST(PluginLoader, RefusesTheWrongKind) {
  PluginLoader plugins = loader();
  const std::string e = error_of([&] { plugins.create<ControlLaw>("unicycle"); });
  EXPECT_NE(e.find("is a dynamics plugin, not a control law plugin"), std::string::npos) << e;
}

TEST(PluginLoader, RefusesAFileThatIsNotALibrary) {
  const std::filesystem::path bogus = std::filesystem::temp_directory_path() / "ascari_bogus_plugin.so";
  { std::ofstream(bogus) << "not an ELF file"; }
  PluginLoader plugins({bogus.parent_path()});
  const std::string e = error_of([&] { plugins.create<ControlLaw>(bogus.string()); });
  EXPECT_NE(e.find("cannot load plugin " + bogus.string()), std::string::npos) << e;
  std::filesystem::remove(bogus);
}

TEST(PluginLoader, DiscoverListsEveryPluginAndReportsBrokenOnes) {
  PluginLoader plugins = loader();
  std::vector<std::string> problems;
  std::vector<std::string> names;
  for (const auto& library : plugins.discover(problems)) names.push_back(library->description().name);
  for (const char* expected : {"go_to_goal", "unicycle", "counting_law", "throwing_law"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  EXPECT_EQ(problems.size(), 2u);  // no_entry and wrong_abi
}

TEST(PluginLoader, SearchPathHasConfigFolderEnvironmentAndBundled) {
  setenv("ASCARI_PLUGIN_PATH", "/a:/b", 1);
  const auto path = default_plugin_path("/cfg");
  unsetenv("ASCARI_PLUGIN_PATH");
  ASSERT_GE(path.size(), 4u);
  EXPECT_EQ(path[0], "/cfg");
  EXPECT_EQ(path[1], "/a");
  EXPECT_EQ(path[2], "/b");
  EXPECT_EQ(path[3].filename(), "plugins");
}
