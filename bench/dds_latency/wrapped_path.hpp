#pragma once

// Round trips through the project's own layer: common/dds Reader/Writer, with
// toIdl() on send and validated fromIdl() on receipt at both ends, as the
// processes of the system do.

#include <memory>

#include "avp/dds/participant.hpp"
#include "ping_path.hpp"

namespace avp::bench {

std::unique_ptr<PingPath> makeWrappedPinger(dds::Participant& participant);
// The echo's entities live as long as the returned handle.
std::shared_ptr<void> startWrappedEcho(dds::Participant& participant);

}  // namespace avp::bench
