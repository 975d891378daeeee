#include "launcher.hpp"

int main(int argc, char** argv) { return ascari::launch_main(argc, argv); }
