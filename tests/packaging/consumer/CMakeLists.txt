# Uses an installed subgoal package: find_package(subgoal) after `cmake --install`, every
# component through the umbrella target.
cmake_minimum_required(VERSION 3.24)
project(subgoal_consumer LANGUAGES CXX)
find_package(subgoal 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE subgoal::subgoal)
