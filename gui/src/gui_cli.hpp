// ascari-gui's command line: [CONFIG] to open, and what the buttons would do, for scripts and
// for the screenshots in the docs: --start, --speed, --duration, --paused, --process-agents,
// --viewers N, and --screenshot FILE (save the window once the run is over, then quit).
#pragma once

namespace ascari::gui {

int gui_main(int argc, char** argv);
// ascari-control: one command to a server's control channel, its reply printed.
int control_main(int argc, char** argv);

}  // namespace ascari::gui
