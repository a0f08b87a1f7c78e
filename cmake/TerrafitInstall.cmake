include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/terrafit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS terrafit ${TERRAFIT_ALL_MODULES} EXPORT terrafitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT terrafitTargets NAMESPACE terrafit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terrafit)
# Bundled data (the terrain library used by `terrafit predict --terrain`): share/terrafit/terrain/.
set(TERRAFIT_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/terrafit)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/terrain DESTINATION ${TERRAFIT_INSTALL_DATADIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/terrafitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/terrafitConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terrafit
  PATH_VARS TERRAFIT_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/terrafitConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/terrafitConfig.cmake ${PROJECT_BINARY_DIR}/terrafitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terrafit)
if(TERRAFIT_TOOLS)
  install(TARGETS terrafit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
