# VTK scene building without Qt: clouds/meshes -> actors, colour modes, picking, offscreen renders.
add_library(fringe_viz STATIC poly_data.cc scene_view.cc)
add_library(fringe::viz ALIAS fringe_viz)
target_include_directories(fringe_viz PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fringe_viz PUBLIC fringe::geometry ${FRINGE_VTK_TARGETS} PRIVATE opencv_imgproc)
vtk_module_autoinit(TARGETS fringe_viz MODULES ${FRINGE_VTK_TARGETS})
fringe_set_options(fringe_viz)
