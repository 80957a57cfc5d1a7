#pragma once

// Conversions from the map file's messages to domain types. Internal to the
// premises loader: callers have validated the message (fields present, ids
// known) before converting.

#include "avp/premises/premises.hpp"
#include "proto/premises.pb.h"

namespace avp {

Vec2 toVec2(const proto::Vec2& v);
Pose2 toPose2(const proto::Pose2& p);
OrientedBox toBox(const proto::Box& b);
Polygon toPolygon(const proto::Polygon& p);
Place toPlace(const proto::Place& p);
Obstacle toObstacle(const proto::Obstacle& o);
Wall toWall(const proto::Wall& w);
Zone toZone(const proto::Zone& z);
LaneGraph toLaneGraph(const proto::Premises& map);

}  // namespace avp
