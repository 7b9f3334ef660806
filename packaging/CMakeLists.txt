# Install rules: the core as a CMake package (find_package(FringeStudio)), the CLI, resources;
# a DEB via CPack. tests/CMakeLists.txt builds packaging/consumer against an installed copy.
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)

get_property(core_targets GLOBAL PROPERTY FRINGE_CORE_TARGETS)
install(TARGETS ${core_targets} EXPORT FringeStudioTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/ DESTINATION include/fringe/core
        FILES_MATCHING PATTERN "*.h")
install(EXPORT FringeStudioTargets NAMESPACE fringe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FringeStudio)
configure_package_config_file(FringeStudioConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/FringeStudioConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FringeStudio)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/FringeStudioConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/FringeStudioConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/FringeStudioConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindFringePCL.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FringeStudio)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/ DESTINATION share/fringe-studio)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fringe-studio)
set(CPACK_PACKAGE_CONTACT "Fringe Studio developers")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Structured-light 3D scanning studio")
include(CPack)
