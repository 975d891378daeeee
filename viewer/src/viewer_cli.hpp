// ascari-viewer's command line: watch a running server, or play a record file; with
// --screenshot, save the view as PNG at a given step or time and exit (works with no display,
// QT_QPA_PLATFORM=offscreen). Exit status: 0 done, 1 a runtime failure (no server, the run
// ended first, a file that cannot be read or written), 2 bad usage.
#pragma once

namespace ascari::viewer {

int viewer_main(int argc, char** argv);

}  // namespace ascari::viewer
