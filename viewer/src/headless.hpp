// Qt without a display aborts ("could not load the Qt platform plugin xcb"). What nobody
// looks at (--help, --version, --screenshot) needs none: it asks for the offscreen platform,
// unless the user chose one (QT_QPA_PLATFORM). Child processes inherit the choice.
#pragma once

#include <QByteArray>

#include <cstring>
#include <initializer_list>

namespace ascari::viewer {

// Call before the QApplication is made.
inline void offscreen_for(int argc, char** argv, std::initializer_list<const char*> windowless_flags) {
  if (qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) return;
  for (int k = 1; k < argc; ++k)
    for (const char* flag : windowless_flags)
      if (std::strcmp(argv[k], flag) == 0) {
        qputenv("QT_QPA_PLATFORM", "offscreen");
        return;
      }
}

}  // namespace ascari::viewer
