# `cmake --install build --prefix P` installs:
#   P/bin/fssim, P/include/fssim/..., P/lib/libfssim_*.a,
#   P/share/fssim/{models,scenarios} (found by the installed fssim: include/fssim/util/data_paths.hpp),
#   P/lib/cmake/fssim/fssimConfig.cmake with the targets fssim::fssim_<part> and fssim::fssim
#   (every part), so that another project's find_package(fssim) gets them.
include(CMakePackageConfigHelpers)

# One target for everything.
add_library(fssim_all INTERFACE)
target_link_libraries(fssim_all INTERFACE ${FSSIM_ALL_PARTS})
set_target_properties(fssim_all PROPERTIES EXPORT_NAME fssim)

install(TARGETS fssim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS fssim_version ${FSSIM_ALL_PARTS} fssim_all EXPORT fssimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/fssim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/scenarios
        DESTINATION ${CMAKE_INSTALL_DATADIR}/fssim)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/fssim)
install(EXPORT fssimTargets NAMESPACE fssim:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fssim)
set(FSSIM_INSTALL_DATA ${CMAKE_INSTALL_DATADIR}/fssim)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fssimConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/fssimConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fssim
                              PATH_VARS FSSIM_INSTALL_DATA)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fssimConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fssimConfig.cmake ${PROJECT_BINARY_DIR}/fssimConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fssim)
