#include "plugin_loader.hpp"

#include "name_list.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <set>

namespace ascari {

namespace fs = std::filesystem;

const char* kind_name(PluginKind kind) {
  switch (kind) {
    case PluginKind::control_law: return "control law";
    case PluginKind::dynamics: return "dynamics";
    case PluginKind::channel: return "channel";
    case PluginKind::world: return "world";
  }
  return "unknown kind";
}

PluginLibrary::PluginLibrary(const fs::path& path) : path_(path) {
  dlerror();
  handle_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle_) {
    const char* why = dlerror();
    throw PluginError("cannot load plugin " + path.string() + ": " + (why ? why : "unknown dlopen error"));
  }
  dlerror();
  using EntryFunction = const PluginEntry* (*)();
  auto function = reinterpret_cast<EntryFunction>(dlsym(handle_, ASCARI_PLUGIN_ENTRY_SYMBOL));
  if (!function) {
    dlclose(handle_);
    throw PluginError("not an ASCARI plugin: " + path.string() + " has no symbol '" ASCARI_PLUGIN_ENTRY_SYMBOL
                      "' (export the class with ASCARI_PLUGIN(Class))");
  }
  entry_ = function();
  if (!entry_ || entry_->abi_version != ASCARI_PLUGIN_ABI_VERSION) {
    const std::string found = entry_ ? std::to_string(entry_->abi_version) : "none";
    dlclose(handle_);
    throw PluginError("plugin " + path.string() + " was built for plugin ABI " + found + ", this ASCARI has ABI " +
                      std::to_string(ASCARI_PLUGIN_ABI_VERSION) + ": rebuild it against this version");
  }
  try {
    description_ = entry_->describe();
  } catch (const std::exception& e) {
    dlclose(handle_);
    throw PluginError("plugin " + path.string() + " failed to describe itself: " + e.what());
  }
}

PluginLibrary::~PluginLibrary() {
  if (handle_) dlclose(handle_);
}

std::vector<fs::path> default_plugin_path(const fs::path& config_directory) {
  std::vector<fs::path> out;
  if (!config_directory.empty()) out.push_back(config_directory);
  if (const char* env = std::getenv("ASCARI_PLUGIN_PATH"))
    for (const std::string& dir : split_list(env, ':')) out.emplace_back(dir);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back(exe.parent_path().parent_path() / ASCARI_PLUGIN_SUBDIR);
  return out;
}

std::shared_ptr<PluginLibrary> PluginLoader::open(const std::string& name, PluginKind expected) {
  if (const auto known = found_.find({name, expected}); known != found_.end()) return known->second;
  const bool is_path = name.find('/') != std::string::npos || name.ends_with(".so");
  std::vector<fs::path> tried;
  if (is_path) {
    fs::path p(name);
    tried.push_back(p.is_absolute() || search_path_.empty() ? p : search_path_.front() / p);
  } else {
    for (const fs::path& dir : search_path_) tried.push_back(dir / (name + ".so"));
  }
  for (const fs::path& candidate : tried) {
    std::error_code ec;
    if (!fs::is_regular_file(candidate, ec)) continue;
    const std::string key = fs::canonical(candidate, ec).string();
    auto found = opened_.find(key);
    std::shared_ptr<PluginLibrary> library =
        found != opened_.end() ? found->second : std::make_shared<PluginLibrary>(fs::path(key));
    opened_[key] = library;
    if (library->kind() != expected)
      throw PluginError("plugin '" + name + "' (" + key + ") is a " + kind_name(library->kind()) + " plugin, not a " +
                        kind_name(expected) + " plugin");
    found_[{name, expected}] = library;
    return library;
  }
  std::string message = "no " + std::string(kind_name(expected)) + " plugin '" + name + "'; tried:";
  for (const fs::path& p : tried) message += " " + p.string();
  std::vector<std::string> problems;
  std::vector<std::string> available;
  for (const auto& library : discover(problems))
    if (library->kind() == expected) available.push_back(library->description().name);
  if (!available.empty()) {
    message += " (available:";
    for (const std::string& a : available) message += " " + a;
    message += ")";
  }
  throw PluginError(message);
}

std::vector<std::shared_ptr<PluginLibrary>> PluginLoader::discover(std::vector<std::string>& problems) {
  std::vector<std::shared_ptr<PluginLibrary>> out;
  std::set<std::string> names;
  for (const fs::path& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".so" && e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      if (names.count(file.stem().string())) continue;
      try {
        const std::string key = fs::canonical(file).string();
        auto found = opened_.find(key);
        std::shared_ptr<PluginLibrary> library = found != opened_.end() ? found->second : std::make_shared<PluginLibrary>(key);
        opened_[key] = library;
        names.insert(file.stem().string());
        out.push_back(library);
      } catch (const std::exception& e) {
        problems.push_back(e.what());
      }
    }
  }
  return out;
}

}  // namespace ascari
