// ascari-launch: starts ascari-server and one ascari-agent per agent-process agent of a
// config on this machine, forwards their output line by line prefixed with who wrote it, and
// stops them all on exit or Ctrl-C, leaving no process behind.
#pragma once

namespace ascari {

int launch_main(int argc, char** argv);

}  // namespace ascari
