// ascari-server's command line: parses the flags, loads the world, runs it, and turns every
// error into one message and an exit status (0 success, 1 runtime failure, 2 bad input or usage).
#pragma once

namespace ascari {

int server_main(int argc, char** argv);

}  // namespace ascari
