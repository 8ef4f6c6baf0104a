// Logged experience: validation, the replay into sources (replayed SARSA and caller Q), the SARSA
// stream recorder and the CSV format. The differential tests check that replaying the library's
// own SARSA stream reproduces a live detection run bit for bit.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/logged_experience.hpp"

using namespace subgoal;

namespace {

bool same_bits(std::span<const double> a, std::span<const double> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// A corridor S . . G: states 0 1 2 3, actions 0 up 1 down 2 left 3 right.
const char* corridor = "#####\n#S.G#\n#####\n";

LoggedExperience tiny_log() {
  LoggedExperience log;
  log.push_back(0, {0, 3, -1.0, 1, false, false}, 3);
  log.push_back(0, {1, 3, 10.0, 2, true, false}, no_action);
  return log;
}

}  // namespace

TEST_CASE("logged experience: SARSA replay on a hand-computed episode") {
  const auto map = std::make_shared<const GridMap>(GridMap::parse(corridor, "corridor"));
  REQUIRE(map->num_states() == 3);
  LoggedExperience log = tiny_log();
  log.next_action.clear();  // a' comes from the next row
  ExperienceReplay replay(3, 4, {}, QSource::replayed_sarsa, SarsaConfig{});
  replay.replay(log.columns());
  // lr(0) = 0.99: Q(0,3) = 0.99 (-1 + 0.9 Q(1,3)) with Q(1,3) = 0 -> -0.99;
  // lr(1) = 0.99 / 1.001: Q(1,3) = lr(1) * 10 (terminal: no bootstrap).
  CHECK(replay.learner().q(0, 3) == doctest::Approx(-0.99));
  CHECK(replay.learner().q(1, 3) == doctest::Approx(0.99 / 1.001 * 10.0));
  CHECK(replay.episodes() == 1);
}

TEST_CASE("logged experience: a truncated end without a' bootstraps on the greedy action") {
  ExperienceReplay replay(3, 4, {}, QSource::replayed_sarsa, SarsaConfig{});
  LoggedExperience first;
  first.push_back(0, {1, 3, 10.0, 2, true, false}, no_action);  // Q(1,3) > 0
  first.next_action.clear();
  replay.replay(first.columns());
  const double q13 = replay.learner().q(1, 3);
  replay.begin_episode(0);
  replay.observe({0, 3, -1.0, 1, false, true});
  replay.end_episode();
  // greedy at state 1 is action 3; lr(1) = 0.99 / 1.001.
  CHECK(replay.learner().q(0, 3) == doctest::Approx(0.99 / 1.001 * (-1.0 + 0.9 * q13)));
}

TEST_CASE("logged experience: replaying the library's SARSA stream reproduces a live run bit for bit") {
  for (const char* room : {"two-rooms", "four-rooms"}) {
    CAPTURE(room);
    const auto map = std::make_shared<const GridMap>(load_benchmark_room(room));
    const GridWorld env(map, GridWorldConfig{});
    DetectionRunConfig config;
    config.episodes = 15;
    const std::uint64_t seed = 7;
    const SourceContext context{map, env.num_actions(), seed};

    FreeEnergySource live(context);
    Sarsa learner(env.num_states(), env.num_actions(), config.sarsa);
    Rng rng(seed);
    SubgoalSource* live_sources[] = {&live};
    const auto records = run_detection(env, learner, live_sources, config, rng);

    const LoggedExperience log = record_sarsa_experience(env, config, seed);
    CHECK(count_episodes(log.columns()) == 15);
    bool any_truncated = false;
    for (auto t : log.truncated) any_truncated = any_truncated || t;
    CHECK(any_truncated);  // the recorded a' at a truncation matters

    FreeEnergySource replayed(context);
    ExperienceReplay replay(env.num_states(), env.num_actions(), {&replayed}, QSource::replayed_sarsa, config.sarsa);
    replay.replay(log.columns());
    CHECK(same_bits(live.scores(), replayed.scores()));
    CHECK(live.subgoals() == replayed.subgoals());
    const QTableView a = learner.view(), b = replay.learner().view();
    CHECK(same_bits({a.values, static_cast<std::size_t>(a.num_states * a.num_actions)},
                    {b.values, static_cast<std::size_t>(b.num_states * b.num_actions)}));
    REQUIRE(replay.history()[0].size() == records.size());
    for (std::size_t e = 0; e < records.size(); ++e)
      CHECK(replay.history()[0][e].subgoals == records[e].sources[0].subgoals);

    // Step by step with the same rows gives the same bits.
    FreeEnergySource stepped(context);
    ExperienceReplay steps(env.num_states(), env.num_actions(), {&stepped}, QSource::replayed_sarsa, config.sarsa);
    for (std::size_t i = 0; i < log.size(); ++i) {
      if (i == 0 || log.episode[i] != log.episode[i - 1]) {
        if (i > 0) steps.end_episode();
        steps.begin_episode(static_cast<StateId>(log.state[i]));
      }
      const std::optional<ActionId> next =
          log.next_action[i] >= 0 ? std::optional<ActionId>(static_cast<ActionId>(log.next_action[i])) : std::nullopt;
      steps.observe({static_cast<StateId>(log.state[i]), static_cast<ActionId>(log.action[i]), log.reward[i],
                     static_cast<StateId>(log.next_state[i]), log.terminated[i] != 0, log.truncated[i] != 0},
                    next);
    }
    steps.end_episode();
    CHECK(same_bits(live.scores(), stepped.scores()));
  }
}

TEST_CASE("logged experience: caller Q mode hands the caller's table to the sources") {
  const auto map = std::make_shared<const GridMap>(GridMap::parse(corridor, "corridor"));
  const SourceContext context{map, 4, 0};
  FreeEnergySource a(context), b(context);
  std::vector<double> q(12, 0.0);
  q[3] = 1.0;
  const LoggedExperience log = tiny_log();
  ExperienceReplay caller(3, 4, {&a}, QSource::caller);
  caller.replay(log.columns(), q, 0.1);
  // The same as feeding the source the fixed view by hand.
  const QTableView view{q.data(), 3, 4, 0.1};
  b.begin_episode(0, view);
  b.observe({0, 3, -1.0, 1, false, false}, view);
  b.observe({1, 3, 10.0, 2, true, false}, view);
  b.end_episode();
  CHECK(same_bits(a.scores(), b.scores()));
  CHECK(a.stats(0, 3).s1 == 1.0);
  CHECK_THROWS_AS(caller.replay(log.columns(), std::span<const double>(q.data(), 5)), ConfigError);
  ExperienceReplay sarsa(3, 4, {});
  CHECK_THROWS_AS(sarsa.replay(log.columns(), q), ConfigError);
}

TEST_CASE("logged experience: validation names the row and column") {
  LoggedExperience log = tiny_log();
  const auto message = [&](int states) {
    try {
      validate_experience(log.columns(), states, 4);
    } catch (const ExperienceError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message(3) == "no error");
  CHECK(message(2) == "row 1, column next_state: 2 is outside [0, 2)");
  log.state[1] = 0;
  CHECK(message(3) == "row 1, column state: 0 is not where row 0 of the same episode ended (1)");
  log = tiny_log();
  log.reward[0] = std::nan("");
  CHECK(message(3) == "row 0, column reward: nan is not a finite number");
  log = tiny_log();
  log.episode[1] = -1;
  CHECK(message(3).rfind("row 1, column episode: episode -1 follows episode 0", 0) == 0);
  log = tiny_log();
  log.push_back(0, {2, 0, 0.0, 2, false, false}, -1);
  CHECK(message(3) == "row 2, column episode: episode 0 continues after its terminated step in row 1");
  log = tiny_log();
  log.action[0] = 4;
  CHECK(message(3) == "row 0, column action: 4 is outside [0, 4)");
  log = tiny_log();
  log.truncated[1] = 1;
  CHECK(message(3) == "row 1, column truncated: a step cannot be both terminated and truncated");
  log = tiny_log();
  log.reward.pop_back();
  CHECK(message(3) == "row 1, column reward: has 1 entries, the state column has 2");
}

TEST_CASE("logged experience: step-by-step misuse throws") {
  ExperienceReplay replay(3, 4, {});
  CHECK_THROWS_AS(replay.observe({0, 3, -1.0, 1, false, false}), Error);
  replay.begin_episode(0);
  CHECK_THROWS_AS(replay.begin_episode(0), Error);
  CHECK_THROWS_AS(replay.observe({1, 3, -1.0, 2, false, false}), Error);  // does not start at 0
  CHECK_THROWS_AS(replay.observe({0, 7, -1.0, 1, false, false}), std::out_of_range);
  CHECK_THROWS_AS(replay.observe({0, 3, std::nan(""), 1, false, false}), ConfigError);
  replay.observe({0, 3, -1.0, 1, false, true});
  CHECK_THROWS_AS(replay.observe({1, 3, -1.0, 2, false, false}), Error);  // after truncation
  replay.end_episode();
  CHECK_THROWS_AS(replay.end_episode(), Error);
}

TEST_CASE("logged experience: CSV round trip and errors with line and column") {
  const LoggedExperience log = tiny_log();
  const std::string text = transitions_to_csv(log.columns());
  CHECK(
      text ==
      "episode,state,action,reward,next_state,terminated,truncated,next_action\n0,0,3,-1,1,0,0,3\n0,1,3,10,2,1,0,-1\n");
  const LoggedExperience back = parse_transitions_csv(text, "t.csv");
  CHECK(back.state == log.state);
  CHECK(back.reward == log.reward);
  CHECK(back.next_action == log.next_action);
  CHECK(back.lines == std::vector<int>{2, 3});

  const auto error = [](const std::string& csv) {
    try {
      const LoggedExperience l = parse_transitions_csv(csv, "t.csv");
      validate_transitions_file(l, 3, 4);
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error("# comment\nstate,episode,action,reward,next_state,terminated,truncated\n3,0,0,0,0,0,0\n") ==
        "t.csv:3:1: state: 3 is outside [0, 3)");
  CHECK(error("episode,state,action,reward,next_state,terminated\n") ==
        "t.csv:1:0: the header lacks the required column 'truncated'");
  CHECK(error("episode,state,action,reward,next_state,terminated,truncated,colour\n") ==
        "t.csv:1:61: unknown column 'colour' (allowed: episode, state, action, reward, next_state, terminated, "
        "truncated, next_action)");
  CHECK(error("episode,state,action,reward,next_state,terminated,truncated\n0,0,x,0,0,0,0\n") ==
        "t.csv:2:5: action: 'x' is not an integer");
  CHECK(error("episode,state,action,reward,next_state,terminated,truncated\n0,0,0,nan,0,0,0\n") ==
        "t.csv:2:7: reward: 'nan' is not a finite number");
  CHECK(error("episode,state,action,reward,next_state,terminated,truncated\n0,0,0,0,0,2,0\n") ==
        "t.csv:2:11: terminated: '2' is not a flag (0, 1, true or false)");
  CHECK(error("episode,state,action,reward,next_state,terminated,truncated\n0,0,0,0\n") ==
        "t.csv:2:0: 4 fields, the header has 7");
  CHECK(error("") == "t.csv:1:0: no header line (the file is empty)");
}
