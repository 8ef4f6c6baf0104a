# subgoal::continuous - the continuous rooms of the paper's Figure 7 / Algorithm 2: geometry and
# environment, the Eigen Q-network, the replay buffer with its spatial index, DQN and the
# continuous model-change detector. Eigen is public: the network's headers use its types.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

subgoal_add_library(continuous
  SOURCES src/geometry.cpp
    src/continuous_rooms.cpp
    src/network.cpp
    src/replay_buffer.cpp
    src/dqn.cpp
    src/model_changes.cpp
  PUBLIC subgoal::core Eigen3::Eigen
  PRIVATE fmt::fmt)
