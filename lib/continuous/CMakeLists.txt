# subgoal::continuous - the continuous rooms of the paper's Figure 7 / Algorithm 2: geometry and
# environment, the Eigen Q-network, the replay buffer with its spatial index, DQN and the
# continuous model-change detector. Eigen is public: the network's headers use its types.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

add_library(subgoal_continuous STATIC
  src/geometry.cpp
  src/continuous_rooms.cpp
  src/network.cpp
  src/replay_buffer.cpp
  src/dqn.cpp
  src/model_changes.cpp
)
add_library(subgoal::continuous ALIAS subgoal_continuous)
set_target_properties(subgoal_continuous PROPERTIES OUTPUT_NAME subgoal_continuous EXPORT_NAME continuous
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(subgoal_continuous PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(subgoal_continuous
  PUBLIC subgoal::core Eigen3::Eigen
  PRIVATE fmt::fmt $<BUILD_INTERFACE:subgoal_warnings>)
