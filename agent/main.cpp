#include "agent_cli.hpp"

int main(int argc, char** argv) { return ascari::agent_main(argc, argv); }
