# Install rules: the core as a CMake package (find_package(FringeStudio)), the CLI, resources;
# a DEB via CPack. tests/CMakeLists.txt builds packaging/consumer against an installed copy.
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)

get_property(core_targets GLOBAL PROPERTY FRINGE_CORE_TARGETS)
install(TARGETS ${core_targets} EXPORT FringeStudioTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/ DESTINATION include/fringe/core COMPONENT dev
        FILES_MATCHING PATTERN "*.h")
install(EXPORT FringeStudioTargets NAMESPACE fringe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FringeStudio
        COMPONENT dev)
configure_package_config_file(FringeStudioConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/FringeStudioConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FringeStudio)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/FringeStudioConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/FringeStudioConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/FringeStudioConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindFringePCL.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FringeStudio COMPONENT dev)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/ DESTINATION share/fringe-studio COMPONENT runtime)

# Desktop integration: a .desktop file, AppStream metainfo, a hicolor SVG icon.
set(FRINGE_APP_ID org.fringestudio.FringeStudio)
if(FRINGE_BUILD_GUI)
  install(FILES desktop/${FRINGE_APP_ID}.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications COMPONENT runtime)
  install(FILES desktop/${FRINGE_APP_ID}.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo COMPONENT runtime)
  install(FILES desktop/${FRINGE_APP_ID}.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps
          COMPONENT runtime)
endif()

# Man pages generated from --help by help2man at build time (when it is installed).
find_program(HELP2MAN help2man)
if(HELP2MAN)
  set(man_targets fringe)
  if(FRINGE_BUILD_GUI)
    list(APPEND man_targets fringe-studio)
  endif()
  foreach(t ${man_targets})
    set(page ${CMAKE_CURRENT_BINARY_DIR}/${t}.1)
    if(t STREQUAL fringe)
      set(what "structured-light 3D scanning from the command line")
    else()
      set(what "structured-light 3D scanning studio")
    endif()
    add_custom_command(OUTPUT ${page}
      COMMAND ${CMAKE_COMMAND} -E env QT_QPA_PLATFORM=offscreen
              ${HELP2MAN} --no-info --no-discard-stderr --name=${what} --output=${page} $<TARGET_FILE:${t}>
      DEPENDS ${t} COMMENT "man page ${t}.1" VERBATIM)
    list(APPEND man_pages ${page})
  endforeach()
  add_custom_target(man_pages ALL DEPENDS ${man_pages})
  install(FILES ${man_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
endif()

# Two packages, split as Debian does: fringe-studio (the programs, data, desktop files, man
# pages) and libfringe-dev (headers, static libraries, the CMake package).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fringe-studio)
set(CPACK_PACKAGE_CONTACT "Fringe Studio developers <fringe-studio@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Structured-light 3D scanning studio")
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME fringe-studio)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libfringe-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_ARCHITECTURE all)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "libopencv-dev, libopencv-contrib-dev, libceres-dev, libeigen3-dev, libpcl-dev, nlohmann-json3-dev")
if(FRINGE_HAS_ARAVIS)
  string(APPEND CPACK_DEBIAN_DEV_PACKAGE_DEPENDS ", libaravis-dev")
endif()
# Summary lines come from CPACK_PACKAGE_DESCRIPTION_SUMMARY / the dev summary; these are the
# bodies (CPack indents the continuation lines).
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "Calibrates a camera and a projector, projects fringe patterns, reconstructs and\nmeshes scans; the fringe command line does the same in batch. Drives GenICam\ncameras through Aravis and UVC webcams; a virtual scanner is built in.")
set(CPACK_COMPONENT_DEV_DESCRIPTION "Headers, static libraries and the CMake package (find_package(FringeStudio)) of\nthe Fringe Studio core.")
# dpkg-shlibdeps finds the libraries; Qt's platform plugins (xcb, wayland) are loaded at run
# time, so it cannot see them.
if(FRINGE_BUILD_GUI)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "qt6-qpa-plugins")
endif()
include(CPack)
