// A config as the GUI offers it: its agent entries as the file lists them (an entry with COUNT
// is one line, with the number of agents it makes), and the config to run when only some
// agents take part: a copy beside the file with the other entries left out and COUNT lowered,
// so that the server and every agent process read the same world, and a shell user can run
// the very same file.
#pragma once

#include "world.hpp"

#include <string>
#include <vector>

namespace ascari::gui {

struct AgentEntry {
  std::string name;        // its `agent:`; with COUNT the agents are name_0, name_1, ...
  bool replicated = false;  // it has COUNT
  std::size_t first = 0;    // index of its first agent in the world
  std::size_t count = 1;    // agents it makes
};

class RunConfig {
public:
  // Throws ConfigError (file:line:column: message).
  explicit RunConfig(const std::string& path);

  const std::string& path() const { return path_; }
  const WorldConfig& world() const { return world_; }
  const std::vector<AgentEntry>& entries() const { return entries_; }

  // The file to run with chosen[k] agents of entry k (0 leaves it out, at most its count):
  // the config itself when every agent takes part, else `.<name>.gui.yaml` beside it.
  // Throws std::runtime_error when nothing is chosen or the copy cannot be written.
  std::string selection_file(const std::vector<std::size_t>& chosen) const;

private:
  std::string path_;
  WorldConfig world_;
  std::vector<AgentEntry> entries_;
};

}  // namespace ascari::gui
