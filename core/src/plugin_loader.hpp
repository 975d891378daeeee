// Finds plugins by bundled name or path, dlopens them, checks their ABI and kind, and creates
// their objects. A library stays loaded while any object created from it lives.
#pragma once

#include <ascari/plugin.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ascari {

class PluginError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class PluginLibrary {
public:
  PluginLibrary(const std::filesystem::path& path);  // throws PluginError
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  const std::filesystem::path& path() const { return path_; }
  PluginKind kind() const { return entry_->kind; }
  const PluginDescription& description() const { return description_; }
  const PluginEntry& entry() const { return *entry_; }

private:
  std::filesystem::path path_;
  void* handle_ = nullptr;
  const PluginEntry* entry_ = nullptr;
  PluginDescription description_;
};

template <class Base>
using PluginObject = std::unique_ptr<Base, std::function<void(Base*)>>;

const char* kind_name(PluginKind kind);

// The folders searched, in order: the config's folder, each of ASCARI_PLUGIN_PATH
// (colon-separated), then the bundled plugins next to the executable (lib/ascari/plugins).
std::vector<std::filesystem::path> default_plugin_path(const std::filesystem::path& config_directory);

class PluginLoader {
public:
  explicit PluginLoader(std::vector<std::filesystem::path> search_path) : search_path_(std::move(search_path)) {}

  // `name` is a bundled name ("go_to_goal" -> go_to_goal.so in the search path) or a path to a
  // .so (relative to the config's folder, the first search folder).
  std::shared_ptr<PluginLibrary> open(const std::string& name, PluginKind expected);

  template <class Base>
  PluginObject<Base> create(const std::string& name) {
    std::shared_ptr<PluginLibrary> library = open(name, Base::plugin_kind);
    Base* object = static_cast<Base*>(library->entry().create());
    return PluginObject<Base>(object, [library](Base* p) { library->entry().destroy(p); });
  }

  // Every loadable plugin in the search path (the first of each name), for --list-plugins;
  // files that fail to load are listed in `problems`.
  std::vector<std::shared_ptr<PluginLibrary>> discover(std::vector<std::string>& problems);

  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }

private:
  std::vector<std::filesystem::path> search_path_;
  std::map<std::string, std::shared_ptr<PluginLibrary>> opened_;  // by resolved path
  // By the name asked for: 10,000 agents with one CONTROLLER look for its file once.
  std::map<std::pair<std::string, PluginKind>, std::shared_ptr<PluginLibrary>> found_;
};

}  // namespace ascari
