# Benchmarks: programs that print JSON (or Google Benchmark). See
# bench/README.md for what each reports and the figures measured here.
add_executable(dds_latency
  dds_latency/main.cpp
  dds_latency/wrapped_path.cpp
  dds_latency/plain_path.cpp)
target_link_libraries(dds_latency PRIVATE avp::dds avp::warnings)

add_executable(conversion_bench conversion_bench.cpp)
target_link_libraries(conversion_bench PRIVATE avp::dds benchmark::benchmark avp::warnings)
target_compile_definitions(conversion_bench PRIVATE AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto")

add_executable(world_bench world_bench.cpp)
target_link_libraries(world_bench PRIVATE avp::sim avp::warnings)
target_compile_definitions(world_bench PRIVATE AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto")

add_executable(parking_bench parking_bench.cpp)
target_link_libraries(parking_bench PRIVATE avp::parking avp::dds avp::warnings)
target_compile_definitions(parking_bench PRIVATE
  AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto"
  AVP_PARKING_SERVER="$<TARGET_FILE:parking_server>")
add_dependencies(parking_bench parking_server)

add_executable(bof_bench bof_bench.cpp)
target_link_libraries(bof_bench PRIVATE avp::car avp::sim benchmark::benchmark avp::warnings)

add_executable(wog_bench wog_bench.cpp)
target_link_libraries(wog_bench PRIVATE avp::car avp::parking avp::sim avp::warnings)
target_compile_definitions(wog_bench PRIVATE AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto")

add_executable(pmp_scenarios pmp_scenarios.cpp)
target_link_libraries(pmp_scenarios PRIVATE avp::car avp::sim avp::parking avp::warnings)
target_compile_definitions(pmp_scenarios PRIVATE
  AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto"
  AVP_SCENARIO_DIR="${AVP_SOURCE_ROOT}/deploy/scenarios/pmp")

add_executable(collision_bench collision_bench.cpp)
target_link_libraries(collision_bench PRIVATE avp::car avp::sim fcl benchmark::benchmark avp::warnings)
target_compile_definitions(collision_bench PRIVATE AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto")

add_executable(motion_eval motion_eval.cpp)
target_link_libraries(motion_eval PRIVATE avp::parking avp::sim avp::warnings)
target_compile_definitions(motion_eval PRIVATE AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto")

# Shared helpers of the benchmark programs.
foreach(b dds_latency world_bench parking_bench wog_bench pmp_scenarios)
  target_include_directories(${b} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
endforeach()
