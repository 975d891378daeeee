#include "gui_cli.hpp"

int main(int argc, char** argv) { return ascari::gui::control_main(argc, argv); }
