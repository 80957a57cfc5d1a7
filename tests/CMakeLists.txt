# Unit tests per library (GoogleTest, registered with CTest).
set(AVP_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_executable(avp_common_tests
  common/geometry_test.cpp
  common/vehicle_model_test.cpp
  common/clock_test.cpp
  common/command_line_test.cpp
  common/logging_test.cpp
  common/lane_graph_test.cpp
  common/premises_loader_test.cpp
)
target_link_libraries(avp_common_tests PRIVATE avp::common avp_map_summary GTest::gtest_main avp::warnings)
target_compile_definitions(avp_common_tests PRIVATE
  AVP_TEST_DATA_DIR="${AVP_TEST_DATA_DIR}"
  AVP_MAPS_DIR="${AVP_SOURCE_ROOT}/deploy/maps"
  AVP_MAP_FORMAT_DOC="${AVP_SOURCE_ROOT}/docs/map-format.md")
gtest_discover_tests(avp_common_tests DISCOVERY_TIMEOUT 60)

# The map checker as a user runs it: exit codes and messages.
add_test(NAME mapcheck.default_map_is_valid
  COMMAND avp_mapcheck ${AVP_SOURCE_ROOT}/deploy/maps/default.textproto)
set_tests_properties(mapcheck.default_map_is_valid PROPERTIES
  PASS_REGULAR_EXPRESSION "default.textproto: OK")
add_test(NAME mapcheck.small_map_is_valid
  COMMAND avp_mapcheck ${AVP_SOURCE_ROOT}/deploy/maps/small.textproto)
set_tests_properties(mapcheck.small_map_is_valid PROPERTIES PASS_REGULAR_EXPRESSION "small.textproto: OK")
add_test(NAME mapcheck.bad_map_exits_2
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:avp_mapcheck>
          -DARGS=${AVP_TEST_DATA_DIR}/maps/overlapping_places.textproto -DEXPECT_CODE=2
          -DEXPECT_OUTPUT=overlapping_places.textproto:[0-9]+:\ error:\ place
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME mapcheck.missing_file_exits_2
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:avp_mapcheck> -DARGS=/nonexistent/map.textproto
          -DEXPECT_CODE=2 -DEXPECT_OUTPUT=no\ such\ file
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)

# ---------------------------------------------------------------- DDS
add_executable(avp_dds_test_peer dds/test_peer.cpp)
target_link_libraries(avp_dds_test_peer PRIVATE avp::dds avp::warnings)

# Without a network: conversions, validation, the topic table and its QoS.
add_executable(avp_dds_unit_tests dds/conversion_test.cpp dds/topics_test.cpp dds/inbox_test.cpp)
target_link_libraries(avp_dds_unit_tests PRIVATE avp::dds GTest::gtest_main avp::warnings)
target_compile_definitions(avp_dds_unit_tests PRIVATE
  AVP_MAPS_DIR="${AVP_SOURCE_ROOT}/deploy/maps"
  AVP_PROTOCOL_DOC="${AVP_SOURCE_ROOT}/docs/protocol.md")
gtest_discover_tests(avp_dds_unit_tests DISCOVERY_TIMEOUT 60)

# Over loopback DDS with a second process. Domain ids 110..139 belong to
# these tests: every test has its own, so that parallel runs never meet.
add_executable(avp_dds_process_tests dds/dds_process_test.cpp)
target_link_libraries(avp_dds_process_tests PRIVATE avp::dds GTest::gtest_main avp::warnings)
target_include_directories(avp_dds_process_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(avp_dds_process_tests PRIVATE AVP_DDS_TEST_PEER="$<TARGET_FILE:avp_dds_test_peer>")
add_dependencies(avp_dds_process_tests avp_dds_test_peer)
gtest_discover_tests(avp_dds_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS process)

# The benchmarks still run (not a timing test: only that they work and report).
if(TARGET dds_latency)
  add_test(NAME bench.dds_latency_reports
    COMMAND dds_latency --json --round-trips 40 --blocks 2 --warmup 10 --load-cars 5 --domain 130)
  set_tests_properties(bench.dds_latency_reports PROPERTIES
    PASS_REGULAR_EXPRESSION "\"udp-loopback\": {\"idle\": {\"wrapper\": {\"rtt_p50_us\": [0-9.]+.*\"ratio_p50\"" TIMEOUT 120 LABELS dds)
  add_test(NAME bench.conversion_bench_runs COMMAND conversion_bench --benchmark_min_time=0.01)
  set_tests_properties(bench.conversion_bench_runs PROPERTIES PASS_REGULAR_EXPRESSION "CarStatusFromIdl/20")
endif()

# ---------------------------------------------------------------- simulator
add_executable(avp_sim_tests sim/laser_test.cpp sim/world_test.cpp sim/tick_barrier_test.cpp sim/demo_referee_test.cpp
  sim/recording_excerpt_test.cpp)
target_link_libraries(avp_sim_tests PRIVATE avp::sim avp_recording_excerpt GTest::gtest_main avp::warnings)
target_compile_definitions(avp_sim_tests PRIVATE
  AVP_MAPS_DIR="${AVP_SOURCE_ROOT}/deploy/maps"
  AVP_SCENARIO_DIR="${AVP_SOURCE_ROOT}/deploy/scenarios/pmp"
  AVP_SIMULATOR_README="${AVP_SOURCE_ROOT}/simulator/README.md")
gtest_discover_tests(avp_sim_tests DISCOVERY_TIMEOUT 60)

# The recording printer as a user runs it.
add_test(NAME recording.missing_file_exits_2
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:avp_recording> -DARGS=/nonexistent/run.pb
          -DEXPECT_CODE=2 -DEXPECT_OUTPUT=cannot\ read\ /nonexistent/run.pb
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME recording.a_bad_point_exits_64
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:avp_recording> "-DARGS=/nonexistent/run.pb;--at;14.5"
          -DEXPECT_CODE=64 -DEXPECT_OUTPUT=--at\ wants\ X,Y
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)

add_executable(avp_world_process_tests sim/world_process_test.cpp)
target_link_libraries(avp_world_process_tests PRIVATE avp::sim avp::dds GTest::gtest_main avp::warnings)
target_include_directories(avp_world_process_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(avp_world_process_tests PRIVATE
  AVP_WORLD="$<TARGET_FILE:avp_world>"
  AVP_BAD_MAP="${AVP_TEST_DATA_DIR}/maps/overlapping_places.textproto")
add_dependencies(avp_world_process_tests avp_world)
gtest_discover_tests(avp_world_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS process)
if(TARGET world_bench)
  add_test(NAME bench.world_bench_reports COMMAND world_bench --json --runs 1 --sim-seconds 2 --cars 4 --pedestrians 10)
  set_tests_properties(bench.world_bench_reports PROPERTIES
    PASS_REGULAR_EXPRESSION "\"scan_us\": [0-9.]+, \"realtime_factor\": [0-9.]+")
endif()

# ---------------------------------------------------------------- parking server
add_executable(avp_parking_tests parking/route_planner_test.cpp parking/journal_test.cpp
  parking/parking_service_test.cpp parking/tracker_test.cpp parking/car_fixes_test.cpp parking/growing_hmm_test.cpp
  parking/motion_patterns_test.cpp parking/car_park_tracking_test.cpp)
target_link_libraries(avp_parking_tests PRIVATE avp::parking GTest::gtest_main avp::warnings)
target_compile_definitions(avp_parking_tests PRIVATE AVP_MAPS_DIR="${AVP_SOURCE_ROOT}/deploy/maps")
gtest_discover_tests(avp_parking_tests DISCOVERY_TIMEOUT 60)

add_executable(avp_parking_process_tests parking/parking_server_process_test.cpp)
target_link_libraries(avp_parking_process_tests PRIVATE avp::dds avp::parking GTest::gtest_main avp::warnings)
target_include_directories(avp_parking_process_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(avp_parking_process_tests PRIVATE
  AVP_PARKING_SERVER="$<TARGET_FILE:parking_server>"
  AVP_MAPS_DIR="${AVP_SOURCE_ROOT}/deploy/maps")
add_dependencies(avp_parking_process_tests parking_server)
gtest_discover_tests(avp_parking_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS process)
if(TARGET parking_bench)
  add_test(NAME bench.parking_bench_reports
    COMMAND parking_bench --json --rounds 2 --domain 165 --state-dir ${CMAKE_CURRENT_BINARY_DIR}/parking-bench-state)
  set_tests_properties(bench.parking_bench_reports PROPERTIES
    PASS_REGULAR_EXPRESSION "\"requests_per_s_2000_places\": [0-9]+.*\"assign_p99_us\": [0-9]+.*\"state_fs\"" TIMEOUT 180 LABELS dds)
endif()

# ---------------------------------------------------------------- car agent
add_executable(avp_car_tests car/bof_test.cpp car/bof_outputs_test.cpp car/bof_reference.cpp car/wog_test.cpp
  car/planning_test.cpp car/planning_world.cpp car/localisation_filter_test.cpp car/mission_test.cpp
  car/navigator_test.cpp car/distance_time_search_test.cpp car/lane_planner_test.cpp car/future_sources_test.cpp car/point_buckets_test.cpp car/parking_manoeuvre_test.cpp
  car/place_entry_test.cpp car/car_agent_test.cpp)
target_link_libraries(avp_car_tests PRIVATE avp::car avp::parking avp::sim GTest::gtest_main avp::warnings)
target_include_directories(avp_car_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/car)
target_compile_definitions(avp_car_tests PRIVATE AVP_DEFAULT_MAP="${AVP_SOURCE_ROOT}/deploy/maps/default.textproto"
  AVP_SMALL_MAP="${AVP_SOURCE_ROOT}/deploy/maps/small.textproto")
gtest_discover_tests(avp_car_tests DISCOVERY_TIMEOUT 60)
# The car agent as a process, with avp_world and parking_server. Domains 170..179.
add_executable(avp_car_process_tests car/car_agent_process_test.cpp)
target_link_libraries(avp_car_process_tests PRIVATE avp::dds GTest::gtest_main avp::warnings)
target_include_directories(avp_car_process_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(avp_car_process_tests PRIVATE
  AVP_CAR_AGENT="$<TARGET_FILE:car_agent>"
  AVP_PARKING_SERVER="$<TARGET_FILE:parking_server>"
  AVP_WORLD="$<TARGET_FILE:avp_world>")
add_dependencies(avp_car_process_tests car_agent parking_server avp_world)
# Their wall-clock limits, inside the tests and in CTest, grow by
# AVP_TEST_TIME_SCALE in a build whose processes run slower (ThreadSanitizer's).
math(EXPR AVP_CAR_PROCESS_TIMEOUT "300 * ${AVP_TEST_TIME_SCALE}")
gtest_discover_tests(avp_car_process_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${AVP_CAR_PROCESS_TIMEOUT}
  LABELS process ENVIRONMENT AVP_TEST_TIME_SCALE=${AVP_TEST_TIME_SCALE})
# A bad option is refused with what is wrong, before any DDS is set up.
add_test(NAME car_agent.a_corridor_out_of_range_is_refused COMMAND car_agent --id car-1 --corridor -1)
set_tests_properties(car_agent.a_corridor_out_of_range_is_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "--corridor must be in 0\\.\\.20 m")
# A bad map exits 2, naming the object and the line, as every program's does.
add_test(NAME car_agent.a_bad_map_exits_2
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:car_agent>
          "-DARGS=--id;car-1;--map;${AVP_TEST_DATA_DIR}/maps/overlapping_places.textproto" -DEXPECT_CODE=2
          -DEXPECT_OUTPUT=overlapping_places.textproto:[0-9]+:\ error:\ place
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
if(TARGET bof_bench)
  add_test(NAME bench.bof_bench_runs COMMAND bof_bench --benchmark_min_time=0.01 --benchmark_filter=/66000)
  set_tests_properties(bench.bof_bench_runs PROPERTIES PASS_REGULAR_EXPRESSION "ns_per_cell")
endif()
if(TARGET pmp_scenarios)
  add_test(NAME bench.pmp_scenarios_reports COMMAND pmp_scenarios --json --limit 2 --nodes 60)
  set_tests_properties(bench.pmp_scenarios_reports PROPERTIES PASS_REGULAR_EXPRESSION "\"mode\": \"noics_cv\"")
endif()
if(TARGET motion_eval)
  add_test(NAME bench.motion_eval_reports COMMAND motion_eval --json --generate 110 --warmup 100)
  set_tests_properties(bench.motion_eval_reports PROPERTIES PASS_REGULAR_EXPRESSION "\"majority_goal_acc_50\": 0\\.[0-9]+")
  add_test(NAME bench.motion_eval_names_a_bad_csv_line
    COMMAND motion_eval --json --csv ${CMAKE_CURRENT_SOURCE_DIR}/data/motion/bad_number.csv)
  set_tests_properties(bench.motion_eval_names_a_bad_csv_line PROPERTIES
    PASS_REGULAR_EXPRESSION "bad_number.csv:7: t, x and y must be numbers")
endif()
# The end-to-end benchmark: a short one-car run reports (without network
# namespaces, which a CI machine may refuse), and a bad option is refused.
add_test(NAME bench.valet_e2e_reports
  COMMAND ${AVP_SOURCE_ROOT}/bench/valet_e2e.sh --cars 1 --pedestrians 0 --duration 40 --domain 166 --no-netns
          --bin ${CMAKE_BINARY_DIR})
set_tests_properties(bench.valet_e2e_reports PROPERTIES
  PASS_REGULAR_EXPRESSION "\"sim_s\": 40\\.0.*\"agent_cpu_s_median\": [0-9.]+.*\"car_dds_bytes\": null"
  TIMEOUT 240 LABELS dds)
add_test(NAME bench.valet_e2e_refuses_a_bad_car_count
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=${AVP_SOURCE_ROOT}/bench/valet_e2e.sh -DARGS=--cars\;0 -DEXPECT_CODE=64
          -DEXPECT_OUTPUT=--cars\ must\ be\ 1..20 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
if(TARGET collision_bench)
  add_test(NAME bench.collision_bench_runs COMMAND collision_bench --benchmark_min_time=0.01)
  set_tests_properties(bench.collision_bench_runs PROPERTIES PASS_REGULAR_EXPRESSION "BM_FclBroadPhase")
endif()
if(TARGET wog_bench)
  add_test(NAME bench.wog_bench_reports COMMAND wog_bench --json --scans 40)
  set_tests_properties(bench.wog_bench_reports PROPERTIES PASS_REGULAR_EXPRESSION "\"size_reduction\": 0\\.[0-9]+")
endif()

# ---------------------------------------------------------------- deployment
# No Docker engine runs here: the compose file is validated as docker-compose
# reads it (its schema, the anchors, the variables), not run.
find_program(AVP_DOCKER_COMPOSE docker-compose)
if(AVP_DOCKER_COMPOSE)
  add_test(NAME deploy.docker_compose_config_is_valid
    COMMAND ${AVP_DOCKER_COMPOSE} -f ${AVP_SOURCE_ROOT}/deploy/docker-compose.yml config)
  set_tests_properties(deploy.docker_compose_config_is_valid PROPERTIES
    PASS_REGULAR_EXPRESSION "car_agent:.*parking_server:.*world:")
else()
  message(WARNING "docker-compose not found: deploy/install-deps.sh installs it; the compose file is not checked")
endif()

# ---------------------------------------------------------------- the whole system
# tests/system/valet_system_test.sh: every process started by
# deploy/run_valet.sh, 3 cars among 10 pedestrians, up to 1500 simulated
# seconds each (130-870 wall s on the 2-core machine). `deploy/avp.sh test`
# runs them after the rest, by themselves, two at once (the label
# `system`). netns exits 77 (skipped) without root or namespaces. Domains
# 181-184, as `deploy/avp.sh system-test`.
set(AVP_SYSTEM_DOMAIN 181)
foreach(mode loopback netns kill-car kill-server)
  add_test(NAME system.${mode}
    COMMAND bash ${AVP_SOURCE_ROOT}/tests/system/valet_system_test.sh ${mode} ${CMAKE_BINARY_DIR} ${AVP_SOURCE_ROOT}
            ${AVP_SYSTEM_DOMAIN})
  set_tests_properties(system.${mode} PROPERTIES TIMEOUT 2400 SKIP_RETURN_CODE 77 LABELS "system;dds")
  math(EXPR AVP_SYSTEM_DOMAIN "${AVP_SYSTEM_DOMAIN} + 1")
endforeach()

# ---------------------------------------------------------------- docs
# The docs stay true to the code: every part's parameter tables against its
# config structs and --help, and no diary (dates, commit hashes) in sources
# or docs. Both read the sources; the first also runs the built programs.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs.parameter_tables_match_the_code
  COMMAND Python3::Interpreter ${AVP_SOURCE_ROOT}/tools/docs/check_parameter_tables.py
    --source-root ${AVP_SOURCE_ROOT} --build-dir ${CMAKE_BINARY_DIR})
add_test(NAME docs.no_dates_or_commit_hashes
  COMMAND Python3::Interpreter ${AVP_SOURCE_ROOT}/tools/docs/check_no_diary.py --source-root ${AVP_SOURCE_ROOT})
