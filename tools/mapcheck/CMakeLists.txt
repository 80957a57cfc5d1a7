add_library(avp_map_summary STATIC map_summary.cpp)
target_include_directories(avp_map_summary PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(avp_map_summary PUBLIC avp::common PRIVATE avp::warnings)

add_executable(avp_mapcheck main.cpp)
target_link_libraries(avp_mapcheck PRIVATE avp_map_summary avp::common avp::warnings)
