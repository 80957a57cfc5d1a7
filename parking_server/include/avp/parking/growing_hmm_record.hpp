#pragma once

#include <expected>
#include <string>

#include "avp/parking/growing_hmm.hpp"
#include "proto/motion_patterns.pb.h"

namespace avp::parking {

proto::GrowingHmmRecord toRecord(const GrowingHmm& hmm);
// Checks everything (finite positions, ids below next_id and unique, edges
// and counts between existing nodes, counts >= 0) before it touches `hmm`;
// the error names the first thing wrong.
std::expected<void, std::string> restoreFromRecord(const proto::GrowingHmmRecord& record, GrowingHmm& hmm);

}  // namespace avp::parking
