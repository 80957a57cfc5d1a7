add_subdirectory(mapcheck)
add_subdirectory(recording)
