# avp_dds: the only code (besides generated code and the process mains) that
# touches Fast DDS: participants, topics and their QoS, typed readers and
# writers, signal handling, and the IDL <-> domain conversions with validation.
add_library(avp_dds STATIC
  src/participant.cpp
  src/qos.cpp
  src/shutdown.cpp
  src/conversion_protocol.cpp
  src/conversion_premises.cpp
  src/conversion_sim.cpp
)
add_library(avp::dds ALIAS avp_dds)
target_include_directories(avp_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avp_dds PUBLIC avp::common avp::idl fastrtps fastcdr PRIVATE avp::warnings)
