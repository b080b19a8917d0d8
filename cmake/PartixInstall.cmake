include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Two export sets, so a host of the engine alone (partix::partix) needs
# none of the scene library's dependencies (toml++).
install(TARGETS partix EXPORT partixTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS partix_scene EXPORT partixSceneTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET partix_mpi)
  install(TARGETS partix_mpi EXPORT partixMpiTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT partixMpiTargets NAMESPACE partix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partix)
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/partix DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET partix_cli)
  install(TARGETS partix_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT partixTargets NAMESPACE partix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partix)
install(EXPORT partixSceneTargets NAMESPACE partix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partix)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/partixConfig.cmake.in
  ${PROJECT_BINARY_DIR}/partixConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partix)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/partixConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/partixConfig.cmake ${PROJECT_BINARY_DIR}/partixConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partix)
