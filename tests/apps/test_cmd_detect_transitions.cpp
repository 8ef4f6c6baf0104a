// `subgoal detect --transitions`: a logged CSV replayed into the sources gives the live run's
// scores bit for bit; bad files exit 2 naming the line and column.
#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_test_helpers.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/io.hpp"
#include "subgoal/logged_experience.hpp"

using namespace subgoal;
using namespace subgoal::testing;

TEST_CASE("cli: detect --transitions on the library's own SARSA log equals the live run") {
  const auto dir = fresh_dir("detect-transitions");
  std::filesystem::create_directories(dir);
  const GridWorld env(load_benchmark_room("two-rooms"), GridWorldConfig{});
  DetectionRunConfig config;
  config.episodes = 10;
  const LoggedExperience log = record_sarsa_experience(env, config, 5);
  const std::string path = (dir / "log.csv").string();
  write_file_atomically(path, transitions_to_csv(log.columns()));
  const std::vector<std::string> common = {
      "detect", "--env", "two-rooms", "--seed", "5", "--source", "free-energy,visit-frequency", "--format", "json"};
  auto live_args = common;
  live_args.insert(live_args.end(), {"--episodes", "10"});
  auto replay_args = common;
  replay_args.insert(replay_args.end(), {"--transitions", path});
  const CliResult live = run_cli(live_args), replayed = run_cli(replay_args);
  REQUIRE(live.code == 0);
  REQUIRE(replayed.code == 0);
  const auto a = nlohmann::json::parse(live.out), b = nlohmann::json::parse(replayed.out);
  for (const char* source : {"free-energy", "visit-frequency"}) {
    CAPTURE(source);
    CHECK(a["runs"][0]["sources"][source]["scores"] == b["runs"][0]["sources"][source]["scores"]);
    CHECK(a["runs"][0]["sources"][source]["subgoals"] == b["runs"][0]["sources"][source]["subgoals"]);
  }
  CHECK(a["summary"] == b["summary"]);
  CHECK(b["transitions"] == path);
  // The table output reports the same metrics.
  auto table_args = replay_args;
  table_args.resize(table_args.size() - 4);
  table_args.insert(table_args.end(), {"--transitions", path});
  const CliResult table = run_cli(table_args);
  CHECK(table.out.find("P@1") != std::string::npos);
  // The header says what was used: the log and its episodes, not a slip that played no part.
  CHECK(table.out.find("(replayed log " + path + ": 10 episodes, seed 5, schedule default)") != std::string::npos);
  CHECK(table.out.find("p = ") == std::string::npos);
  // The flags of a run have no meaning for a replayed log: refused, not ignored.
  for (const char* flag : {"--slip", "--episodes", "--start", "--acting", "--max-steps"}) {
    CAPTURE(flag);
    const std::string value = std::string(flag) == "--start"    ? "map"
                              : std::string(flag) == "--acting" ? "epsilon-greedy"
                              : std::string(flag) == "--slip"   ? "0.33"
                                                                : "10";
    const CliResult r = run_cli({"detect", "--env", "two-rooms", "--transitions", path, flag, value});
    CHECK(r.code == 2);
    CHECK(r.err.find(std::string("error: ") + (flag + 2) + ": " + flag + " describes a run") == 0);
  }
}

TEST_CASE("cli: detect --transitions with a bad file exits 2 naming the line and column") {
  const auto dir = fresh_dir("detect-transitions-bad");
  std::filesystem::create_directories(dir);
  const auto check = [&](const std::string& text, const std::string& message) {
    const std::string path = (dir / "bad.csv").string();
    write_file_atomically(path, text);
    const CliResult r = run_cli({"detect", "--env", "two-rooms", "--transitions", path});
    CHECK(r.code == 2);
    CHECK(r.err == "error: " + path + ":" + message + "\n");
    CHECK(r.out.empty());
  };
  const std::string header = "episode,state,action,reward,next_state,terminated,truncated\n";
  check(header + "0,0,0,-1,0,0,0\n0,0,7,-1,0,0,0\n", "3:5: action: 7 is outside [0, 4)");
  check(header + "0,0,0,-1,1,0,0\n0,2,0,-1,0,0,0\n", "3:3: state: 2 is not where row 0 of the same episode ended (1)");
  check(header + "0,0,0,abc,1,0,0\n", "2:7: reward: 'abc' is not a finite number");
  check("episode,state\n", "1:0: the header lacks the required column 'action'");
  // Files that are no log at all: exit 2 naming the file, before any work (issue 24).
  check(header, " the log holds no transition (no row after the header)");
  check("", "1:0: no header line (the file is empty)");
  const auto refused = [&](const std::string& path, const std::string& message) {
    const CliResult r = run_cli({"detect", "--env", "two-rooms", "--transitions", path});
    CHECK(r.code == 2);
    CHECK(r.err == "error: " + path + ": " + message + "\n");
  };
  refused((dir / "none.csv").string(), "cannot read the transition log: No such file or directory");
  refused(dir.string(), "is a folder, not a transition log");
  refused("/dev/zero", "a NUL byte at offset 0: not a text file");  // once read until memory ran out
  write_file_atomically((dir / "nul.csv").string(), header + std::string("0,0,0,-1,1,0,0\n\0", 16 + 1));
  refused((dir / "nul.csv").string(), fmt::format("a NUL byte at offset {}: not a text file", header.size() + 15));
  const CliResult runs =
      run_cli({"detect", "--env", "two-rooms", "--runs", "2", "--transitions", (dir / "bad.csv").string()});
  CHECK(runs.code == 2);
  CHECK(runs.err.find("runs") != std::string::npos);
}

TEST_CASE("cli: detect --transitions refuses, before the replay, a log whose graph is beyond the eigen-solver") {
  // 125,001 one-step episodes with fresh states on both sides: 250,002 distinct states on a
  // 250,500-state map, more than the sparse solver's 250,000; 125,000 of them (250,000) are accepted.
  const auto dir = fresh_dir("detect-transitions-spectral");
  std::filesystem::create_directories(dir);
  auto log_of = [&](int rows) {
    std::string text = "episode,state,action,reward,next_state,terminated,truncated\n";
    for (int i = 0; i < rows; ++i) text += fmt::format("{},{},0,-1,{},0,1\n", i, 2 * i, 2 * i + 1);
    const std::string path = (dir / fmt::format("log{}.csv", rows)).string();
    write_file_atomically(path, text);
    return path;
  };
  const std::vector<std::string> args = {"detect",       "--env",         "open:501x500", "--source",
                                         "eigenoptions", "--no-progress", "--transitions"};
  auto refused = args, accepted = args;
  refused.push_back(log_of(125'001));
  accepted.push_back(log_of(125'000));
  // No solve within the log (the accepted graph would take seconds): only the refusal is tested.
  // (Its moves 2i -> 2i + 1 wrap across rows of the map: allowed, with a note.)
  accepted.insert(accepted.end(),
                  {"--param", "eigenoptions.recompute-every=1000000", "--format", "csv", "--allow-impossible-moves"});
  const CliResult r = run_cli(refused);
  CHECK(r.code == 2);
  CHECK(r.err ==
        "error: eigenoptions: the run's experience can reach 250002 distinct states (of the map's 250500), more than "
        "the sparse eigen-solver's limit of 250000; use fewer episodes or steps per episode (--episodes, "
        "--max-steps), a shorter log or a smaller map\n");
  CHECK(r.out.empty());
  const CliResult a = run_cli(accepted);
  CAPTURE(a.err);
  CHECK(a.code == 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("cli: detect --transitions refuses a move the map does not allow - or replays it with a note when allowed") {
  const auto dir = fresh_dir("detect-transitions-moves");
  std::filesystem::create_directories(dir);
  // two-rooms-v1: the start (state 0) moves right to state 1; state 0 -> state 5 is not one move.
  const std::string header = "episode,state,action,reward,next_state,terminated,truncated\n";
  const std::string path = (dir / "moves.csv").string();
  write_file_atomically(path, header + "0,0,3,-1,1,0,0\n0,1,3,-1,1,0,0\n0,1,2,-1,0,0,0\n0,0,3,-1,5,0,1\n");
  const std::vector<std::string> args = {"detect", "--env", "two-rooms", "--transitions", path, "--no-progress"};
  const CliResult r = run_cli(args);
  CHECK(r.code == 2);
  CHECK(r.err == "error: " + path +
                     ":5:0: 1 of 4 logged moves are impossible on 'two-rooms-v1' (through a wall or between "
                     "non-neighbours), the first from state 0 to 5; check that the log belongs to this map, or replay "
                     "it anyway with --allow-impossible-moves\n");
  auto allowed = args;
  allowed.push_back("--allow-impossible-moves");
  const CliResult a = run_cli(allowed);
  CHECK(a.code == 0);
  CHECK(a.err.find("note: " + path + ": 1 of 4 logged moves are impossible") != std::string::npos);
  const CliResult without =
      run_cli({"detect", "--env", "two-rooms", "--episodes", "2", "--allow-impossible-moves", "--no-progress"});
  CHECK(without.code == 2);
  CHECK(without.err == "error: allow-impossible-moves: applies to a replayed log only: give --transitions FILE\n");
  std::filesystem::remove_all(dir);
}

TEST_CASE("impossible_moves: the rows whose next state no action reaches") {
  const auto map = std::make_shared<const GridMap>(load_benchmark_room("two-rooms"));
  const GridWorld env(map);
  LoggedExperience log;
  // A move, a bump into the wall (stays), a jump of two cells, a move back.
  for (const auto& [s, a, next] :
       std::vector<std::array<std::int64_t, 3>>{{0, 3, 1}, {0, 0, 0}, {0, 3, 2}, {1, 2, 0}}) {
    log.episode.push_back(0);
    log.state.push_back(s);
    log.action.push_back(a);
    log.next_state.push_back(next);
    log.reward.push_back(-1);
    log.terminated.push_back(0);
    log.truncated.push_back(0);
  }
  CHECK(impossible_moves(log.columns(), env) == std::vector<std::size_t>{2});
  CHECK(env.deterministic_step(0, 3).next_state == 1);  // the hand-computed layout above
  CHECK(env.deterministic_step(0, 0).next_state == 0);
}

TEST_CASE("count_observed_states counts the distinct states of both state columns") {
  const std::vector<std::int64_t> episode{0, 0, 1}, state{3, 4, 3}, action{0, 1, 2}, next_state{4, 7, 3};
  const std::vector<double> reward{0, 0, 0};
  const std::vector<std::uint8_t> flags{0, 0, 0};
  const ExperienceColumns log{episode, state, action, reward, next_state, flags, flags, {}};
  CHECK(count_observed_states(log, 8) == 3);  // {3, 4, 7}
  CHECK(count_observed_states(ExperienceColumns{}, 8) == 0);
}
