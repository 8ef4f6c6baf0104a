// A downstream project that needs only a grid world and the free-energy detector.
#include <iostream>
#include <memory>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"

int main() {
  using namespace subgoal;
  auto map = std::make_shared<const GridMap>(load_benchmark_room("two-rooms"));
  GridWorld env(map);
  FreeEnergySource detector(SourceContext{map, env.num_actions(), 1});
  SubgoalSource* sources[] = {&detector};
  Sarsa learner(env.num_states(), env.num_actions());
  Rng rng(1);
  DetectionRunConfig config;
  config.episodes = 3;
  const auto history = run_detection(env, learner, sources, config, rng);
  std::cout << "core only: episodes " << history.size() << "\n";
  return history.size() == 3 ? 0 : 1;
}
