#include "gui_cli.hpp"

int main(int argc, char** argv) { return ascari::gui::gui_main(argc, argv); }
