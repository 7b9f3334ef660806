# Core libraries, bottom to top. Each folder is one target; a layer links only layers below it.
# None of them links Qt or VTK (tests/core_layering_test.cmake checks the sources too).
add_subdirectory(base)
add_subdirectory(geometry)
add_subdirectory(patterns)
add_subdirectory(decode)
add_subdirectory(reconstruct)
add_subdirectory(calib)
add_subdirectory(mesh)
add_subdirectory(registration)
add_subdirectory(sim)
add_subdirectory(devices)
add_subdirectory(pipeline)
