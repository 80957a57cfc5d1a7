# avp_parking: the parking server's logic (no DDS inside); parking_server wires it to DDS.
add_library(avp_parking_proto STATIC proto/journal.proto proto/motion_patterns.proto)
protobuf_generate(TARGET avp_parking_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(avp_parking_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(avp_parking_proto PUBLIC protobuf::libprotobuf)

add_library(avp_parking STATIC
  src/route_planner.cpp
  src/parking_state.cpp
  src/place_allocator.cpp
  src/journal.cpp
  src/durable_file.cpp
  src/parking_service.cpp
  src/assignment.cpp
  src/multi_target_tracker.cpp
  src/car_fixes.cpp
  src/car_park_tracking.cpp
  src/grow_when_required.cpp
  src/growing_hmm.cpp
  src/motion_model.cpp
  src/motion_filter.cpp
  src/motion_prediction.cpp
  src/motion_patterns.cpp
  src/growing_hmm_record.cpp
)
add_library(avp::parking ALIAS avp_parking)
target_include_directories(avp_parking PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avp_parking PUBLIC avp::common avp_parking_proto PRIVATE avp::warnings)

add_executable(parking_server parking_server_main.cpp)
target_link_libraries(parking_server PRIVATE avp::parking avp::dds avp::warnings)
target_compile_definitions(parking_server PRIVATE AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto")
