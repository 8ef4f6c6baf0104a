# Uses only the core of an installed subgoal package. The other libraries' third-party packages
# are made unfindable, so configuring proves that the core needs fmt alone.
cmake_minimum_required(VERSION 3.24)
project(subgoal_core_consumer LANGUAGES CXX)
foreach(pkg Eigen3 Boost TBB nlohmann_json PkgConfig CLI11 doctest benchmark)
  set(CMAKE_DISABLE_FIND_PACKAGE_${pkg} ON)
endforeach()
find_package(subgoal 0.1 REQUIRED COMPONENTS core)
if(TARGET subgoal::baselines OR TARGET subgoal::study)
  message(FATAL_ERROR "find_package(subgoal COMPONENTS core) loaded more than the core")
endif()
add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE subgoal::core)
