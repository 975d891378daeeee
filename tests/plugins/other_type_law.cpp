// Listens on topic "chat" expecting another message type than chatter_law sends.
#include <ascari/transceiver.hpp>

#include <memory>

namespace {

struct NotChat {
  int value = 0;
  template <class Archive> void serialize(Archive& a) { a(value); }
};

class OtherTypeLaw : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() { return {"other_type_law", "1", "receives another type on 'chat'", {}}; }
  void init(ascari::AgentSetup& agent) override { in_ = std::make_unique<ascari::Receiver<NotChat>>(agent, "chat"); }
  void control(ascari::ControlStep&) override { in_->receive(); }

private:
  std::unique_ptr<ascari::Receiver<NotChat>> in_;
};

}  // namespace

ASCARI_PLUGIN(OtherTypeLaw)
