#include "viewer_cli.hpp"

int main(int argc, char** argv) { return ascari::viewer::viewer_main(argc, argv); }
