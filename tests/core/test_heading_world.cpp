// Heading rooms (MiniGrid-style: state = cell x heading, actions turn left, turn right, forward):
// hand-computed steps on a tiny map, the slip's draw order against a naive re-implementation,
// exact outcomes, the neighbourhood graph, the `motion` directive and the `heading:NAME` names.
#include <doctest/doctest.h>

#include <map>
#include <memory>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/heading_world.hpp"
#include "subgoal/random.hpp"
#include "subgoal/state_graph.hpp"

using namespace subgoal;

namespace {

// Cells (row-major free cells): 0 = (1,1) start, 1 = (1,2), 2 = (1,3) goal, 3 = (2,2).
constexpr const char* tiny = "name tiny\n#####\n#S.G#\n##.##\n#####\n";

std::shared_ptr<const GridMap> tiny_map() { return std::make_shared<const GridMap>(GridMap::parse(tiny, "tiny")); }

HeadingWorld tiny_world(double slip = 0.0) {
  GridWorldConfig c;
  c.slip = slip;
  return HeadingWorld(tiny_map(), c);
}

constexpr StateId at(StateId cell, Heading h) { return HeadingWorld::state_of(cell, h); }

}  // namespace

TEST_CASE("heading rooms: turns stay in the cell, forward moves in the heading's direction (by hand)") {
  const HeadingWorld w = tiny_world();
  CHECK(w.num_states() == 16);
  CHECK(w.num_actions() == 3);
  // Turning: up -> left (turn left), up -> right (turn right), left -> up (turn right).
  CHECK(w.deterministic_step(at(0, Heading::up), HeadingWorld::turn_left).next_state == at(0, Heading::left));
  CHECK(w.deterministic_step(at(0, Heading::up), HeadingWorld::turn_right).next_state == at(0, Heading::right));
  CHECK(w.deterministic_step(at(0, Heading::left), HeadingWorld::turn_right).next_state == at(0, Heading::up));
  CHECK(w.deterministic_step(at(0, Heading::up), HeadingWorld::turn_left).reward == -1.0);
  // Forward: facing right from the start enters cell 1; facing up bumps the wall (stays, -10).
  const StepResult east = w.deterministic_step(at(0, Heading::right), HeadingWorld::forward);
  CHECK(east.next_state == at(1, Heading::right));
  CHECK(east.reward == -1.0);
  CHECK_FALSE(east.terminated);
  const StepResult bump = w.deterministic_step(at(0, Heading::up), HeadingWorld::forward);
  CHECK(bump.next_state == at(0, Heading::up));
  CHECK(bump.reward == -10.0);
  // Facing down from cell 1 enters cell 3; facing right from cell 1 enters the goal under that heading.
  CHECK(w.deterministic_step(at(1, Heading::down), HeadingWorld::forward).next_state == at(3, Heading::down));
  const StepResult goal = w.deterministic_step(at(1, Heading::right), HeadingWorld::forward);
  CHECK(goal.next_state == at(2, Heading::right));
  CHECK(goal.reward == 10.0);
  CHECK(goal.terminated);
  for (int h = 0; h < 4; ++h) CHECK(w.is_terminal(at(2, static_cast<Heading>(h))));
  CHECK_FALSE(w.is_terminal(at(1, Heading::right)));
}

TEST_CASE("heading rooms: step follows the reference draw order (u, then below(3) on a slip)") {
  const HeadingWorld w = tiny_world(0.4);
  Rng rng(11), naive(11);
  int slips = 0;
  for (int i = 0; i < 2000; ++i) {
    const StateId s = (i * 7) % 16;
    const ActionId a = i % 3;
    const StepResult got = w.step(s, a, rng);
    const double u = naive.uniform();
    const ActionId taken = u < 0.4 ? naive.below(3) : a;
    slips += u < 0.4;
    const StepResult want = w.deterministic_step(s, taken);
    REQUIRE(got.next_state == want.next_state);
    REQUIRE(got.reward == want.reward);
  }
  CHECK(rng.next() == naive.next());  // the same number of draws
  CHECK(slips > 700);
  CHECK(slips < 900);
}

TEST_CASE("heading rooms: outcomes are exact (1 - p + p/3 for the action taken, p/3 for the others)") {
  const HeadingWorld w = tiny_world(0.3);
  // At the start facing right: forward -> cell 1, the turns -> up and down.
  const auto out = w.outcomes(at(0, Heading::right), HeadingWorld::forward);
  std::map<StateId, double> p;
  double total = 0.0;
  for (const Outcome& o : out) {
    p[o.next_state] += o.probability;
    total += o.probability;
  }
  CHECK(total == doctest::Approx(1.0));
  CHECK(p[at(1, Heading::right)] == doctest::Approx(0.7 + 0.1));
  CHECK(p[at(0, Heading::up)] == doctest::Approx(0.1));
  CHECK(p[at(0, Heading::down)] == doctest::Approx(0.1));
  CHECK_THROWS_AS((void)w.outcomes(16, 0), std::out_of_range);
  CHECK_THROWS_AS((void)w.outcomes(0, 3), std::out_of_range);
}

TEST_CASE("heading rooms: reset draws the start cell, then the heading as below(4)") {
  const HeadingWorld w = tiny_world();
  Rng rng(5), naive(5);
  for (int i = 0; i < 50; ++i) {
    const StateId s = w.reset(rng);
    CHECK(HeadingWorld::cell_of(s) == 0);
    CHECK(static_cast<int>(HeadingWorld::heading_of(s)) == naive.below(4));
  }
}

TEST_CASE("heading rooms: one hop of the neighbourhood is the 3x3 window of cells under every heading") {
  const HeadingWorld w(std::make_shared<const GridMap>(load_benchmark_room("four-rooms")));
  const CompactGraph& g = *w.neighbourhood();
  CHECK(is_state_graph(g));
  HopBall ball(g);
  const GridMap& map = w.map();
  for (StateId cell = 0; cell < map.num_states(); ++cell) {
    int window = 0;  // free cells at Chebyshev distance <= 1
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc)
        window += map.state_at({map.cell(cell).row + dr, map.cell(cell).col + dc}) ? 1 : 0;
    for (int h = 0; h < 4; ++h) {
      const auto around = ball.around(HeadingWorld::state_of(cell, static_cast<Heading>(h)), 1);
      REQUIRE(static_cast<int>(around.size()) == 4 * window);
    }
  }
  // The moves graph: each state is linked to its two turns and to where forward takes it.
  const CompactGraph moves = heading_move_graph(tiny_world());
  const auto n = moves.neighbours(at(0, Heading::right));
  CHECK(std::vector<int>(n.begin(), n.end()) ==
        std::vector<int>{at(0, Heading::up), at(0, Heading::down), at(1, Heading::right)});
}

TEST_CASE("heading rooms: the motion directive and the heading:NAME names") {
  const GridMap text = GridMap::parse(std::string(tiny) + "motion heading\n", "tiny");
  CHECK(text.motion() == Motion::heading);
  CHECK(GridMap::parse(text.to_text(), "again").motion() == Motion::heading);
  CHECK(GridMap::parse(tiny, "tiny").motion() == Motion::compass);
  CHECK_THROWS_WITH_AS((void)GridMap::parse(std::string(tiny) + "motion diagonal\n", "tiny"),
                       doctest::Contains("'motion' takes one word: compass"), ParseError);
  CHECK_THROWS_WITH_AS((void)GridMap::parse("name t\n#####\n#S.G#\n#####\nmotion heading\ntransfer 1 1 -> 1 2\n", "t"),
                       doctest::Contains("a transfer action, which heading motion"), ParseError);

  const GridMap four = load_benchmark_room("heading:four-rooms");
  CHECK(four.name() == "heading:four-rooms-v1");
  CHECK(four.motion() == Motion::heading);
  CHECK(canonical_room_name("heading:four-rooms") == "heading:four-rooms-v1");
  CHECK(load_benchmark_room("heading:rooms-v1:seed=3").name() == "heading:rooms-v1:seed=3");
  CHECK(default_episode_cap(four) == 2 * load_benchmark_room("four-rooms").episode_cap());
  CHECK_THROWS_WITH_AS((void)load_benchmark_room("heading:open:10x10"), doctest::Contains("not on large maps"),
                       ConfigError);
  CHECK_THROWS_WITH_AS((void)load_benchmark_room("heading:heading:four-rooms"), doctest::Contains("given twice"),
                       ConfigError);
  CHECK_THROWS_WITH_AS((void)load_benchmark_room("heading:transfer-rooms"), doctest::Contains("transfer action"),
                       ConfigError);
  CHECK_THROWS_AS((void)load_benchmark_room("heading:no-such-room"), ConfigError);
}

TEST_CASE("heading rooms: the world of a heading map, its source context and the oracle's ground truth") {
  const auto map = std::make_shared<const GridMap>(load_benchmark_room("heading:four-rooms"));
  const World world = make_world(map);
  REQUIRE(std::holds_alternative<HeadingWorld>(world));
  CHECK(num_states(world) == 4 * map->num_states());
  const SourceContext context = source_context(world, 7);
  CHECK(context.map == nullptr);
  CHECK(context.num_states() == 4 * map->num_states());
  CHECK(context.num_actions == 3);
  REQUIRE(context.truth_groups.size() == map->bottleneck_groups().size());
  for (std::size_t g = 0; g < context.truth_groups.size(); ++g)
    CHECK(context.truth_groups[g].size() == 4 * map->bottleneck_groups()[g].size());
  DetectionRunConfig run;
  run.episodes = 3;
  CHECK(observed_state_bound(*map, run) ==
        std::min<long long>(4LL * map->num_states(), 3LL * (default_episode_cap(*map) + 1)));
  CHECK(std::holds_alternative<GridWorld>(
      make_world(std::make_shared<const GridMap>(load_benchmark_room("four-rooms")))));
}
