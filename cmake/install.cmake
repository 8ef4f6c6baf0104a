# `cmake --install` exports a find_package(subgoal) package with one component per library:
# core, continuous, baselines, options, study and figures, plus the umbrella subgoal::subgoal.
# Each component has its own export set and dependency file, so
# `find_package(subgoal COMPONENTS core)` looks for fmt alone (subgoalConfig.cmake.in).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(SUBGOAL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/subgoal)

function(subgoal_install_component component target include_root)
  install(TARGETS ${target} EXPORT subgoal-${component}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY ${include_root}/subgoal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT subgoal-${component}-targets NAMESPACE subgoal:: DESTINATION ${SUBGOAL_CMAKE_DIR})
endfunction()

subgoal_install_component(core subgoal_core ${PROJECT_SOURCE_DIR}/lib/core/include)
subgoal_install_component(continuous subgoal_continuous ${PROJECT_SOURCE_DIR}/lib/continuous/include)
subgoal_install_component(baselines subgoal_baselines ${PROJECT_SOURCE_DIR}/baselines/include)
subgoal_install_component(options subgoal_options ${PROJECT_SOURCE_DIR}/options/include)
subgoal_install_component(study subgoal_study ${PROJECT_SOURCE_DIR}/apps/study/include)
subgoal_install_component(figures subgoal_figures ${PROJECT_SOURCE_DIR}/apps/figures/include)

configure_package_config_file(cmake/subgoalConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/subgoalConfig.cmake
  INSTALL_DESTINATION ${SUBGOAL_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/subgoalConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/subgoalConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/subgoalConfigVersion.cmake
        DESTINATION ${SUBGOAL_CMAKE_DIR})
