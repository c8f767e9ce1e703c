# `cmake --install` puts the headers, the libraries, the command-line tool and a CMake package
# (coactiveConfig.cmake) whose targets are coactive::core, coactive::learning_core, ...,
# coactive::coactive (docs/install.md). Two export sets: what learns and ranks from feature
# vectors (core, learning_core: Eigen and nlohmann-json only), and the rest, whose
# dependencies (urdfdom, KDL, FCL, assimp, OMPL, TBB, dlib, SQLite, cpp-httplib) the package
# looks for only when a component of it is asked for.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(coactive_light_targets coactive_core coactive_learning_core)
set(coactive_full_targets coactive_kdl coactive_ompl coactive_robot coactive_collision coactive_planning
    coactive_features coactive_learning coactive_eval coactive_suites coactive_store coactive_server coactive_coactive)
foreach(target IN LISTS coactive_light_targets coactive_full_targets)
  string(REGEX REPLACE "^coactive_" "" exported ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${exported})
endforeach()

set(coactive_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/coactive)
install(TARGETS ${coactive_light_targets} EXPORT coactiveLearningCoreTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${coactive_full_targets} EXPORT coactiveTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS coactive_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/coactive DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT coactiveLearningCoreTargets NAMESPACE coactive:: DESTINATION ${coactive_cmake_dir})
install(EXPORT coactiveTargets NAMESPACE coactive:: DESTINATION ${coactive_cmake_dir})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/coactiveConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/coactiveConfig.cmake INSTALL_DESTINATION ${coactive_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/coactiveConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/coactiveConfig.cmake ${PROJECT_BINARY_DIR}/coactiveConfigVersion.cmake
        DESTINATION ${coactive_cmake_dir})
