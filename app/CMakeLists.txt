add_subdirectory(fringe)
