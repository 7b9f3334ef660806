add_executable(fringe-studio main.cc)
target_link_libraries(fringe-studio PRIVATE fringe::ui)
fringe_set_options(fringe-studio)
install(TARGETS fringe-studio RUNTIME DESTINATION bin)
