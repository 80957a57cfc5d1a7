# avp_sim: the simulated car park (no DDS inside), used in-process by tests
# and benchmarks; avp_world serves it over DDS.
add_library(avp_sim_proto STATIC proto/scenario.proto proto/recording.proto)
protobuf_generate(TARGET avp_sim_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(avp_sim_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(avp_sim_proto PUBLIC protobuf::libprotobuf)

add_library(avp_sim STATIC
  src/scene.cpp
  src/laser_scanner.cpp
  src/sim_car.cpp
  src/walk_planner.cpp
  src/pedestrians.cpp
  src/scripted_actor.cpp
  src/scenario.cpp
  src/odometry_sensor.cpp
  src/infrastructure_sensor.cpp
  src/collision_monitor.cpp
  src/world.cpp
  src/tick_barrier.cpp
  src/recorder.cpp
  src/demo_referee.cpp
  src/run_picture.cpp
  src/run_summary.cpp
)
add_library(avp::sim ALIAS avp_sim)
target_include_directories(avp_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avp_sim PUBLIC avp::common avp_sim_proto PRIVATE avp::warnings)

add_executable(avp_world world_main.cpp)
target_link_libraries(avp_world PRIVATE avp::sim avp::dds avp::warnings)
target_compile_definitions(avp_world PRIVATE AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto")
