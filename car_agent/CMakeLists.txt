# avp_car: the car agent's algorithms (no DDS inside): the Bayesian Occupancy
# Filter and its outputs, the wavelet occupancy grid, the laser model; the
# model of the future, the ICS checker and Partial Motion Planning (OMPL).
add_library(avp_car STATIC
  src/bayesian_occupancy_filter.cpp
  src/bof_outputs.cpp
  src/haar.cpp
  src/laser_marking.cpp
  src/log_odds_grid.cpp
  src/wavelet_occupancy_grid.cpp
  src/static_obstacle_field.cpp
  src/future_model.cpp
  src/point_buckets.cpp
  src/trajectory.cpp
  src/ics_checker.cpp
  src/partial_motion_planner.cpp
  src/pmp_driver.cpp
  src/trajectory_tracker.cpp
  src/itinerary_follower.cpp
  src/parking_manoeuvre.cpp
  src/place_manoeuvres.cpp
  src/zone_stop.cpp
  src/navigator.cpp
  src/localisation_filter.cpp
  src/mission.cpp
  src/car_perception.cpp
  src/future_sources.cpp
  src/blind_spot_memory.cpp)
add_library(avp::car ALIAS avp_car)
target_include_directories(avp_car PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avp_car PUBLIC avp::common PRIVATE avp::ompl OpenMP::OpenMP_CXX avp::warnings)

# The car's process: DDS wired to the library.
add_executable(car_agent car_agent_main.cpp)
target_link_libraries(car_agent PRIVATE avp_car avp::dds avp::warnings)
