# The car agent's libraries (no DDS inside), one target per idea, the
# dependencies running one way:
#   avp_car_prediction   what moves and where it will be (discs, predicted paths)
#   avp_car_perception   the laser into the WOG and the BOF       -> prediction
#   avp_car_localisation the EKF of odometry and the car park's fixes
#   avp_car_planning     the model of the future, ICS, PMP, navigation -> prediction
#   avp_car_mission      the car's side of the protocol
#   avp_car              the CarAgent core: all of them, one cycle at a time
# and car_agent, the process: DDS wired to the core.
function(avp_car_library name)
  cmake_parse_arguments(ARG "" "DIR" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DIR}/include)
  target_link_libraries(${name} PUBLIC avp::common ${ARG_PUBLIC} PRIVATE avp::warnings ${ARG_PRIVATE})
endfunction()

avp_car_library(avp_car_prediction DIR prediction SOURCES prediction/src/predicted_obstacle.cpp)

avp_car_library(avp_car_perception DIR perception
  SOURCES
    perception/src/bayesian_occupancy_filter.cpp
    perception/src/bof_outputs.cpp
    perception/src/haar.cpp
    perception/src/laser_marking.cpp
    perception/src/log_odds_grid.cpp
    perception/src/wavelet_occupancy_grid.cpp
    perception/src/car_perception.cpp
    perception/src/blind_spot_memory.cpp
  PUBLIC avp_car_prediction
  PRIVATE OpenMP::OpenMP_CXX)

avp_car_library(avp_car_localisation DIR localisation SOURCES localisation/src/localisation_filter.cpp)

avp_car_library(avp_car_planning DIR planning
  SOURCES
    planning/src/static_obstacle_field.cpp
    planning/src/point_buckets.cpp
    planning/src/future_model.cpp
    planning/src/trajectory.cpp
    planning/src/ics_checker.cpp
    planning/src/partial_motion_planner.cpp
    planning/src/reference_path.cpp
    planning/src/distance_time_search.cpp
    planning/src/lane_planner.cpp
    planning/src/pmp_driver.cpp
    planning/src/trajectory_tracker.cpp
    planning/src/itinerary_follower.cpp
    planning/src/parking_manoeuvre.cpp
    planning/src/place_manoeuvres.cpp
    planning/src/zone_stop.cpp
    planning/src/navigator.cpp
  PUBLIC avp_car_prediction
  PRIVATE avp::ompl)

avp_car_library(avp_car_mission DIR mission SOURCES mission/src/mission.cpp)

avp_car_library(avp_car DIR agent
  SOURCES agent/src/future_sources.cpp agent/src/car_agent.cpp agent/src/car_agent_trace.cpp
  PUBLIC avp_car_perception avp_car_localisation avp_car_planning avp_car_mission)
add_library(avp::car ALIAS avp_car)

add_executable(car_agent car_agent_main.cpp)
target_link_libraries(car_agent PRIVATE avp_car avp::dds avp::warnings)
