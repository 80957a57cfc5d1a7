cmake_minimum_required(VERSION 3.25)
project(AVP VERSION 0.1.0 DESCRIPTION "Automated Valet Parking" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# C++23 for std::expected ("a value or the reason it was rejected").
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(AVP_BUILD_TESTS "Build the test suite" ON)
set(AVP_TEST_TIME_SCALE 1 CACHE STRING "Factor on the process tests' wall-clock limits (an integer; a sanitizer build sets more)")
# deploy/avp.sh sanitize builds a tree with AVP_SANITIZE=thread (docs/testing.md).
set(AVP_SANITIZE "" CACHE STRING "Instrument every target with a sanitizer: thread, address or undefined (empty: none)")
if(AVP_SANITIZE)
  if(NOT AVP_SANITIZE MATCHES "^(thread|address|undefined)$")
    message(FATAL_ERROR "AVP_SANITIZE must be thread, address or undefined, not '${AVP_SANITIZE}'")
  endif()
  add_compile_options(-fsanitize=${AVP_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${AVP_SANITIZE})
endif()
option(AVP_BUILD_BENCHMARKS "Build the benchmarks" ON)

# Debian's FCL is built with 16-byte Eigen alignment; every translation unit
# that sees an Eigen or FCL type must agree on it (docs/design.md, Platform facts).
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)

# Warnings apply to our own targets only (see avp_warnings); generated code is
# compiled without them.
add_library(avp_warnings INTERFACE)
target_compile_options(avp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
add_library(avp::warnings ALIAS avp_warnings)

# ---------------------------------------------------------------- dependencies
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(fcl REQUIRED)
find_package(Protobuf 3.21 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)

# OMPL 1.5 exports no target, and its config lists ODE and Boost libraries that
# our code does not call; wrap just libompl and its headers in one target.
find_package(ompl REQUIRED)
list(GET OMPL_LIBRARIES 0 AVP_OMPL_LIBRARY)
add_library(avp_ompl INTERFACE)
target_include_directories(avp_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(avp_ompl INTERFACE ${AVP_OMPL_LIBRARY})
add_library(avp::ompl ALIAS avp_ompl)

find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

if(AVP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(AVP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# ---------------------------------------------------------------- project
set(AVP_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(simulator)
add_subdirectory(parking_server)
add_subdirectory(car_agent)
add_subdirectory(tools)

if(AVP_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# After bench/: the tests also check that the benchmarks run.
if(AVP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
