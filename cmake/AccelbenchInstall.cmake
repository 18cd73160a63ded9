include(CMakePackageConfigHelpers)
set(_study_parts sys scenario io plot engine scale)
set(_include_dirs model sim calib)
foreach(part ${_study_parts})
  list(APPEND _include_dirs study/${part})
  list(APPEND _study_targets accelbench_study_${part})
endforeach()
foreach(dir ${_include_dirs})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(TARGETS accelbench_model accelbench_sim accelbench_calib ${_study_targets} accelbench_study
  accelbench_bullet
  EXPORT accelbenchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS accelbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT accelbenchTargets NAMESPACE accelbench:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/accelbench)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/accelbenchConfig.cmake.in
  ${PROJECT_BINARY_DIR}/accelbenchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/accelbench)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/accelbenchConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/accelbenchConfig.cmake ${PROJECT_BINARY_DIR}/accelbenchConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/accelbench)
