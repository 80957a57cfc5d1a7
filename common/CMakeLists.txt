# avp_common: geometry, vehicle model, clock, logging, configuration and the
# premises (map) model. No DDS in here; common/dds (Foundation II) adds that.

add_library(avp_common_proto STATIC proto/geometry.proto proto/premises.proto)
protobuf_generate(TARGET avp_common_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(avp_common_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(avp_common_proto PUBLIC protobuf::libprotobuf)

add_library(avp_common STATIC
  src/geometry/pose2.cpp
  src/geometry/segment.cpp
  src/geometry/polygon.cpp
  src/geometry/oriented_box.cpp
  src/geometry/polyline.cpp
  src/geometry/ray.cpp
  src/vehicle/vehicle_params.cpp
  src/vehicle/vehicle_model.cpp
  src/time/clock.cpp
  src/util/logging.cpp
  src/util/command_line.cpp
  src/util/text_proto.cpp
  src/util/child_process.cpp
  src/premises/lane_graph.cpp
  src/premises/premises.cpp
  src/premises/premises_conversion.cpp
  src/premises/premises_validation.cpp
  src/premises/premises_loader.cpp
  src/protocol/messages.cpp
  src/protocol/rejection.cpp
)
add_library(avp::common ALIAS avp_common)
target_include_directories(avp_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avp_common
  PUBLIC Eigen3::Eigen spdlog::spdlog fmt::fmt avp_common_proto protobuf::libprotobuf
  PRIVATE avp::warnings)
add_subdirectory(dds)
