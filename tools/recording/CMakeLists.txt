add_library(avp_recording_excerpt STATIC recording_excerpt.cpp)
target_include_directories(avp_recording_excerpt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(avp_recording_excerpt PUBLIC avp::sim PRIVATE avp::warnings)

add_executable(avp_recording main.cpp)
target_link_libraries(avp_recording PRIVATE avp_recording_excerpt avp::sim avp::common avp::warnings)
