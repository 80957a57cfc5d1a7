#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "avp/parking/motion_patterns.hpp"
#include "avp/parking/multi_target_tracker.hpp"
#include "avp/premises/premises.hpp"
#include "avp/protocol/messages.hpp"

namespace avp::parking {

struct CarParkTrackingConfig {
  MultiTargetTrackerConfig tracker;
  // The tracks go out at most this often: six sensors' frames at 10 Hz
  // would otherwise send every track 60 times a second to every car, whose
  // planning cycles run at 10 Hz.
  double publish_period_s = 0.1;
  double fix_period_s = 0.1;  // at most one localisation fix per car this often
};

// What the tracking publishes after a batch of frames.
struct TrackingOutputs {
  std::optional<MovingObjects> moving;
  std::vector<LocalisationFix> fixes;
};

// The server's view of what moves (docs/design.md, Tracking): the
// infrastructure's frames feed a multi-target tracker, whose confirmed
// tracks are published with the motion patterns' predictions (an AVP car's
// track with its id, by constant velocity: its intentions are its own
// trajectory), and each AVP car's track becomes that car's localisation
// fix. Ended trajectories are learnt, but never an AVP car's (they stop and
// go as told). DDS-free: parking_server wires it (tests/parking:
// CarParkTracking.*).
class CarParkTracking {
 public:
  CarParkTracking(const Premises& premises, MotionPatterns& motion, CarParkTrackingConfig config = {});
  // The tracker's coverage test refers to this object: it stays where it is.
  CarParkTracking(const CarParkTracking&) = delete;
  CarParkTracking& operator=(const CarParkTracking&) = delete;

  void onCarStatus(const CarStatus& status);
  void onDetections(const Detections& frame);
  // What goes out after a batch of messages: something only if the batch
  // brought frames and the publish period has passed.
  TrackingOutputs publish(TimeNs now);
  // Trajectories learnt since the last call (the caller saves the model).
  std::size_t takeLearnt();

  const MultiTargetTracker& tracker() const { return tracker_; }

 private:
  const Premises& premises_;
  MotionPatterns& motion_;
  CarParkTrackingConfig config_;
  MultiTargetTracker tracker_;
  bool tracked_ = false;  // frames came in this batch
  TimeNs last_moving_;
  std::map<std::string, CarStatus> statuses_;          // the latest of each car
  std::map<std::string, std::uint32_t> track_of_car_;  // each AVP car's track, as last picked
  std::map<std::string, TimeNs> last_fix_;
  std::set<std::uint32_t> avp_car_tracks_;  // tracks that were an AVP car's: not learnt from
  std::size_t learnt_ = 0;
};

// The confirmed tracks as published on avp/moving_objects: an AVP car's
// (`car_of_track`) with its id and constant velocity, the others with the
// motion patterns' predictions every 0.5 s up to 5 s and their goals where
// their class has a model, else constant-velocity predictions whose spread
// comes from the track's covariance.
MovingObjects movingObjects(const MultiTargetTracker& tracker, const MotionPatterns& motion,
                            const std::map<std::uint32_t, std::string>& car_of_track, TimeNs now);

}  // namespace avp::parking
