// ascari-agent's command line: one process running the control laws of one or more agents
// of a world, connected to an ascari-server. Exit 0 when the server ends the run, 1 on a
// failure (refused, server lost, control law failed), 2 on bad input or usage.
#pragma once

namespace ascari {

int agent_main(int argc, char** argv);

}  // namespace ascari
