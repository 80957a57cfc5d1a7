add_subdirectory(mapcheck)
