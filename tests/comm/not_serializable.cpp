// Must not compile: the static_assert of Sender<T> explains why (checked by ctest).
#include <ascari/transceiver.hpp>

struct NoSerialize {
  int x;
};

void f(ascari::AgentSetup& agent) { ascari::Sender<NoSerialize> s(agent, "t"); }
