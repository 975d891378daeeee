// Writes one valid frame of each type into the folder given, as seeds for the fuzzer.
#include "frame_codec.hpp"

#include <fstream>
#include <string>

using namespace ascari::wire;

template <class Payload>
void write(const std::string& dir, const char* name, FrameType type, const Payload& p) {
  FrameEncoder encoder;
  const auto frame = encoder.encode(type, 1, 42, p);
  std::ofstream(dir + "/" + name, std::ios::binary).write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(frame.size()));
}

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string dir = argv[1];
  write(dir, "hello", FrameType::hello, Hello{"agent", 1, {"a", "b"}, "0123456789abcdef", "t"});
  write(dir, "welcome", FrameType::welcome, Welcome{{0, 1}, 7});
  write(dir, "refusal", FrameType::refusal, Refusal{"no"});
  write(dir, "state", FrameType::step_state, StepState{0.5, {{0, {1, 2, 3}}, {1, {4, 5, 6}}}});
  write(dir, "commands", FrameType::step_commands, StepCommands{{{0, {1, 2}}}});
  write(dir, "failure", FrameType::agent_failure, AgentFailure{"agent 'a', step 3: boom"});
  write(dir, "shutdown", FrameType::shutdown, Shutdown{"finished"});
}
