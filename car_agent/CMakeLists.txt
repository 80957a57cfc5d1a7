# avp_car: the car agent's algorithms (no DDS inside). So far: the Bayesian
# Occupancy Filter's core (issue 6, in progress).
add_library(avp_car STATIC src/bayesian_occupancy_filter.cpp src/bof_outputs.cpp)
add_library(avp::car ALIAS avp_car)
target_include_directories(avp_car PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avp_car PUBLIC avp::common PRIVATE OpenMP::OpenMP_CXX avp::warnings)
