# Install rules and a DEB package (CPack). The consumer smoke test lives in packaging/consumer.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/ DESTINATION share/fringe-studio)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fringe-studio)
set(CPACK_PACKAGE_CONTACT "Fringe Studio developers")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Structured-light 3D scanning studio")
include(CPack)
