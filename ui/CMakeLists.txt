# The studio's Qt6 Widgets library (fringe_ui) and, below it, the Qt-free VTK scene (ui/viz).
set(FRINGE_VTK_TARGETS VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel
    VTK::RenderingCore VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingAnnotation
    VTK::RenderingFreeType VTK::FiltersSources VTK::IOGeometry)
add_subdirectory(viz)

set(CMAKE_AUTOMOC ON)
add_library(fringe_ui STATIC options_panel.cc
  vtk_view.cc map_view.cc projector_window.cc scan_controller.cc live_preview.cc live3d_runner.cc
  scan_list.cc studio_session.cc main_window.cc main_window_docks.cc main_window_actions.cc main_window_calibration.cc main_window_devices.cc camera_panel.cc scan_panel.cc virtual_panel.cc view3d_panel.cc
  worker.cc screenshots.cc calibration_wizard.cc registration_panel.cc
  calibration/calibration_model.cc calibration/calibration_model_device.cc calibration/board_page.cc calibration/source_page.cc calibration/views_page.cc
  calibration/solve_page.cc calibration/summary_page.cc calibration/image_overlay_view.cc
  calibration/coverage_view.cc calibration/error_bar_chart.cc)
add_library(fringe::ui ALIAS fringe_ui)
target_include_directories(fringe_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fringe_ui PUBLIC fringe::viz fringe::pipeline fringe::registration Qt6::Widgets Qt6::OpenGLWidgets
                                       ${FRINGE_VTK_TARGETS}
                                PRIVATE opencv_imgproc opencv_calib3d)
vtk_module_autoinit(TARGETS fringe_ui MODULES ${FRINGE_VTK_TARGETS})
fringe_set_options(fringe_ui)
target_compile_definitions(fringe_ui PRIVATE FRINGE_VERSION="${PROJECT_VERSION}")
