#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "avp/parking/multi_target_tracker.hpp"
#include "avp/protocol/messages.hpp"

namespace avp::parking {

// The AVP cars among the tracks: each car's track is the confirmed vehicle
// track within 2.5 m of the middle of the car as its status reports it (the
// status only picks the track: what is fused into the track is the
// infrastructure's detections alone, docs/design.md, Tracking) — the one it
// had in `previous` (car to track) if that is still there, else the nearest;
// a car that reports driving takes no track that stands (a parked
// neighbour's can be nearer than the car's own lagging track as it swings
// in, and would feed it fixes 2.5 m off). Statuses older than 1 s pick
// nothing. Pinned by CarFixes.ADrivingCarTakesNoStandingTrackAndKeepsItsOwn.
std::map<std::uint32_t, std::string> carTracks(const MultiTargetTracker& tracker,
                                               const std::map<std::string, CarStatus>& statuses, TimeNs now,
                                               const std::map<std::string, std::uint32_t>& previous = {});

// The infrastructure's fix of a car from its track: the middle of its body
// (the cameras see the body, not the axle). A heading only where the track's
// velocity can say it: the car reports that it drives (forward, or in reverse:
// the heading is then against the velocity) and the track moves, within
// `kFixHeadingAgreement` of the way the car reports it faces. A car at rest
// has no heading in its track — a person walking past, taken into it for a
// frame or two, gives it a velocity — and a heading 0.8 rad off passes the
// localisation's gate at the floor variance (0.2 rad)^2: fused, such fixes
// would turn a standing car's estimate. Pinned by
// CarFixes.NoHeadingForACarAtRestWhoseTrackMoves.
inline constexpr double kFixMovingSpeed = 0.5;          // m/s, of the track and of the car's status
inline constexpr double kFixHeadingAgreement = 0.5;     // rad
LocalisationFix fixOf(const Track& track, const std::string& car, const CarStatus* status, TimeNs now);

}  // namespace avp::parking
