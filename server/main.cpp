#include "server_cli.hpp"

int main(int argc, char** argv) { return ascari::server_main(argc, argv); }
