// Experience protocols (experience.hpp): the draw order of docs/specification.md replayed by a
// naive loop, the invariants of each protocol, the two loops (run_detection and
// record_sarsa_experience) producing the same stream, and the errors.
#include <doctest/doctest.h>

#include <set>

#include "core_test_helpers.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experience.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/heading_world.hpp"
#include "subgoal/io.hpp"
#include "subgoal/logged_experience.hpp"

using namespace subgoal;
using subgoal::test::room;

namespace {

/// Every transition of a detection run, with its episode index.
struct Log final : TransitionObserver {
  std::vector<Transition> steps;
  std::vector<int> episode;
  std::vector<StateId> starts;
  int current = -1;
  void on_episode_begin(StateId s) override {
    ++current;
    starts.push_back(s);
  }
  void on_step(const Transition& t) override {
    steps.push_back(t);
    episode.push_back(current);
  }
};

template <class Env>
Log run(const Env& env, const ExperienceProtocol& protocol, int episodes, std::uint64_t seed,
        std::vector<EpisodeRecord>* records = nullptr) {
  Sarsa learner(env.num_states(), env.num_actions());
  DetectionRunConfig config;
  config.episodes = episodes;
  config.experience = protocol;
  Rng rng(seed);
  Log log;
  TransitionObserver* observers[] = {&log};
  auto history = run_detection(env, learner, {}, config, rng, {{}, observers, {}});
  if (records) *records = std::move(history);
  return log;
}

ExperienceProtocol protocol(const char* name, ParamMap params = {}) { return make_experience(name, params); }

}  // namespace

TEST_CASE("experience random-walk: one below4() per action, against a naive loop over the reference stream") {
  const auto m = room("four-rooms");
  const GridWorld env(m);  // slip 0.33: each step draws u, and below4() on a slip
  const std::uint64_t seed = 5;
  const Log log = run(env, protocol("random-walk"), 3, seed);
  // The naive loop: start at S; a = below4(); per step u (and the slip's below4), then a' = below4()
  // unless the step ended the episode at the goal.
  Rng rng(seed);
  std::size_t i = 0;
  const int cap = default_episode_cap(*m);
  for (int e = 0; e < 3; ++e) {
    StateId s = m->start();
    ActionId a = rng.below4();
    for (int t = 0; t < cap; ++t, ++i) {
      REQUIRE(i < log.steps.size());
      const double u = rng.uniform();
      const StepResult r = env.deterministic_step(s, u < 0.33 ? rng.below4() : a);
      CHECK(log.steps[i].state == s);
      CHECK(log.steps[i].action == a);
      CHECK(log.steps[i].next_state == r.next_state);
      if (r.terminated) {
        ++i;
        break;
      }
      a = rng.below4();
      s = r.next_state;
    }
  }
  CHECK(i == log.steps.size());
}

TEST_CASE("experience random-starts: the first draw of each episode is its start, uniform over non-goal states") {
  const auto m = room("two-rooms");
  const GridWorld env(m);
  const Log log = run(env, protocol("random-starts"), 300, 9);
  std::vector<StateId> non_goal;
  for (StateId s = 0; s < env.num_states(); ++s)
    if (s != m->goal()) non_goal.push_back(s);
  // Episode 0's start is the run's first draw.
  Rng rng(9);
  CHECK(log.starts.front() == non_goal[static_cast<std::size_t>(rng.below(static_cast<int>(non_goal.size())))]);
  std::set<StateId> seen(log.starts.begin(), log.starts.end());
  CHECK(seen.count(m->goal()) == 0);
  CHECK(seen.size() > non_goal.size() / 2);  // 300 uniform draws over the non-goal cells
}

TEST_CASE("experience multi-goal: the goal list is drawn first, each block of K episodes ends only at its goal") {
  const auto m = room("four-rooms");
  const GridWorld env(m);
  const ExperienceProtocol p = protocol("multi-goal", {{"period", "4"}, {"goals", "3"}});
  const Log log = run(env, p, 20, 21);
  std::vector<StateId> candidates;
  for (StateId s : m->reachable_states())
    if (s != m->start()) candidates.push_back(s);
  CHECK(candidates.size() == static_cast<std::size_t>(m->num_states() - 1));  // four-rooms is connected
  Rng rng(21);
  std::vector<StateId> goals;
  for (int g = 0; g < 3; ++g)
    goals.push_back(candidates[static_cast<std::size_t>(rng.below(static_cast<int>(candidates.size())))]);
  int terminations = 0;
  for (std::size_t i = 0; i < log.steps.size(); ++i) {
    const StateId goal = goals[static_cast<std::size_t>((log.episode[i] / 4) % 3)];
    CAPTURE(i);
    if (log.steps[i].terminated) {
      CHECK(log.steps[i].next_state == goal);
      ++terminations;
    }
    // Entering the block's goal always ends the episode; the map's own goal is an ordinary cell.
    if (log.steps[i].next_state == goal) CHECK(log.steps[i].terminated);
  }
  CHECK(terminations > 0);
}

TEST_CASE("experience explorer: bonus 0 is the task agent bit for bit, a large bonus spreads the visits") {
  const auto m = room("four-rooms");
  const GridWorld env(m);
  std::vector<EpisodeRecord> task_records, zero_records;
  const Log task = run(env, ExperienceProtocol{}, 8, 3, &task_records);
  const Log zero = run(env, protocol("explorer", {{"bonus", "0"}}), 8, 3, &zero_records);
  REQUIRE(task.steps.size() == zero.steps.size());
  for (std::size_t i = 0; i < task.steps.size(); ++i) {
    CHECK(task.steps[i].state == zero.steps[i].state);
    CHECK(task.steps[i].action == zero.steps[i].action);
  }
  auto distinct = [](const Log& log, std::size_t n) {
    std::set<StateId> s;
    for (std::size_t i = 0; i < std::min(n, log.steps.size()); ++i) s.insert(log.steps[i].next_state);
    return s.size();
  };
  // Over the first 300 steps (fixed seed 3), the bonus reaches more cells than the task agent.
  const Log big = run(env, protocol("explorer", {{"bonus", "20"}}), 8, 3);
  CAPTURE(distinct(task, 300));
  CAPTURE(distinct(big, 300));
  CHECK(distinct(big, 300) > distinct(task, 300));
}

TEST_CASE("experience on heading rooms: random-starts and multi-goal keep their invariants") {
  const auto m = std::make_shared<const GridMap>(load_benchmark_room("four-rooms").with_heading_motion());
  const HeadingWorld env(m);
  const Log starts = run(env, protocol("random-starts"), 60, 4);
  std::set<int> headings;
  for (StateId s : starts.starts) {
    CHECK(!env.is_terminal(s));
    headings.insert(static_cast<int>(HeadingWorld::heading_of(s)));
  }
  CHECK(headings.size() == 4);
  const Log goals = run(env, protocol("multi-goal", {{"period", "2"}}), 10, 4);
  std::set<StateId> ends;
  for (const Transition& t : goals.steps)
    if (t.terminated) ends.insert(HeadingWorld::cell_of(t.next_state));
  CHECK(ends.size() >= 2);  // more than one goal cell ended episodes
}

TEST_CASE("experience: record_sarsa_experience gives run_detection's stream under every protocol") {
  const auto m = room("two-rooms");
  const GridWorld env(m);
  for (const char* name : {"task", "random-walk", "random-starts", "multi-goal", "explorer"}) {
    CAPTURE(name);
    DetectionRunConfig config;
    config.episodes = 6;
    config.experience = protocol(name);
    const LoggedExperience recorded = record_sarsa_experience(env, config, 11);
    const Log live = run(env, config.experience, 6, 11);
    REQUIRE(recorded.size() == live.steps.size());
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      CHECK(recorded.episode[i] == live.episode[i]);
      CHECK(recorded.state[i] == live.steps[i].state);
      CHECK(recorded.action[i] == live.steps[i].action);
      CHECK(recorded.reward[i] == live.steps[i].reward);
      CHECK(recorded.next_state[i] == live.steps[i].next_state);
      CHECK(static_cast<bool>(recorded.terminated[i]) == live.steps[i].terminated);
    }
  }
}

TEST_CASE("experience: names, parameters and conflicts are refused with the parameter named") {
  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const ConfigError& e) {
      return e.parameter() + " | " + e.what();
    }
    return "no error";
  };
  CHECK(message([] { (void)make_experience("bogus"); }).find("experience | experience: unknown protocol 'bogus'") == 0);
  CHECK(message([] { (void)make_experience("logged"); }).find("--transitions") != std::string::npos);
  CHECK(message([] { (void)make_experience("random-walk", {{"period", "3"}}); }).find("experience.period |") == 0);
  CHECK(message([] { (void)make_experience("multi-goal", {{"period", "0"}}); }).find("experience.period |") == 0);
  CHECK(message([] { (void)make_experience("multi-goal", {{"goals", "x"}}); }).find("experience.goals |") == 0);
  CHECK(message([] { (void)make_experience("explorer", {{"bonus", "-1"}}); }).find("experience.bonus |") == 0);
  CHECK(message([] { (void)make_experience("explorer", {{"bonus", "nan"}}); }).find("experience.bonus |") == 0);
  CHECK(message([] { (void)make_experience("explorer", {{"beta", "1"}}); }).find("experience.beta |") == 0);
  DetectionRunConfig config;
  config.experience = make_experience("random-walk");
  config.acting = ActingMode::free_energy;
  CHECK(message([&] { config.validate(); }).find("experience | ") == 0);
  config.acting = ActingMode::epsilon_greedy;
  CHECK(message([&] { config.validate(); }) == "no error");
  CHECK(experience_params(make_experience("multi-goal", {{"period", "7"}})) ==
        ParamMap{{"goals", "10"}, {"period", "7"}});
  CHECK(experience_params(make_experience("task")).empty());
  CHECK(experience_protocols().back().name == "logged");
}

TEST_CASE("experience: the page lists every protocol and every parameter with its default and range") {
  const std::string page = read_file(std::string(SUBGOAL_SOURCE_DIR) + "/docs/experience.md");
  for (const ExperienceInfo& info : experience_protocols()) {
    CAPTURE(info.name);
    if (info.parameters.empty()) CHECK(page.find("| `" + info.name + "` | | | |") != std::string::npos);
    for (const ParamDescriptor& d : info.parameters) {
      CAPTURE(d.key);
      CHECK(page.find("| `" + info.name + "` | `" + d.key + "` | `" + d.default_value + "` | " + d.allowed + " |") !=
            std::string::npos);
    }
  }
}
