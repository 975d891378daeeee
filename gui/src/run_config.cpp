#include "run_config.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace ascari::gui {

namespace {
// The mapping that holds AGENTS, in any of the layouts the loader reads (docs/config.md): a
// mapping or a list of mappings, AGENTS inside WORLD or beside it.
YAML::Node agents_holder(YAML::Node root) {
  const auto in = [](YAML::Node map) -> YAML::Node {
    if (!map.IsMap()) return YAML::Node();
    if (map["AGENTS"]) return map;
    if (map["WORLD"] && map["WORLD"].IsMap() && map["WORLD"]["AGENTS"]) return map["WORLD"];
    return YAML::Node();
  };
  if (root.IsSequence())
    for (YAML::Node item : root)
      if (YAML::Node found = in(item)) return found;
  return in(root);
}
}  // namespace

RunConfig::RunConfig(const std::string& path) : path_(path), world_(load_world_file(path)) {
  // The agents an entry makes are consecutive and share its place in the file.
  const YAML::Node list = agents_holder(YAML::LoadFile(path))["AGENTS"];
  for (std::size_t i = 0; i < world_.agents.size(); ++i) {
    if (!entries_.empty() && world_.agents[entries_.back().first].where.str() == world_.agents[i].where.str()) {
      ++entries_.back().count;
      continue;
    }
    const YAML::Node item = list[entries_.size()];
    entries_.push_back({item["agent"].as<std::string>(), static_cast<bool>(item["COUNT"]), i, 1});
  }
}

std::string RunConfig::selection_file(const std::vector<std::size_t>& chosen) const {
  bool all = true, any = false;
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    all = all && chosen[k] == entries_[k].count;
    any = any || chosen[k] > 0;
  }
  if (!any) throw std::runtime_error("no agent takes part: choose at least one");
  if (all) return path_;

  YAML::Node root = YAML::LoadFile(path_);
  YAML::Node holder = agents_holder(root);
  const YAML::Node list = holder["AGENTS"];
  YAML::Node kept(YAML::NodeType::Sequence);
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    if (chosen[k] == 0) continue;
    YAML::Node item = YAML::Clone(list[k]);
    if (entries_[k].replicated) item["COUNT"] = std::min(chosen[k], entries_[k].count);
    kept.push_back(item);
  }
  holder["AGENTS"] = kept;
  YAML::Emitter out;
  out << root;

  const std::filesystem::path source(path_);
  const std::filesystem::path file = source.parent_path() / ("." + source.stem().string() + ".gui.yaml");
  const std::filesystem::path partial = file.string() + ".partial";
  {
    std::ofstream f(partial);
    f << "# Written by ascari-gui: " << source.filename().string() << " with only the agents chosen to take part.\n"
      << out.c_str() << "\n";
    if (!f) throw std::runtime_error("cannot write " + partial.string() + " (the folder of the config must be writable)");
  }
  std::filesystem::rename(partial, file);
  return file.string();
}

}  // namespace ascari::gui
