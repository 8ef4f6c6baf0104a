#pragma once
/// \file logged_experience.hpp
/// Experience logged by any agent, fed to any `SubgoalSource`: the column layout of a transition
/// log, its validation, the replay that gives every source the learner view it expects, a CSV
/// reader and writer (docs/transitions-format.md), and a recorder of the library's own SARSA
/// stream for differential tests. The Python module and `subgoal detect --transitions` both use it.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/sarsa.hpp"
#include "subgoal/source.hpp"

namespace subgoal {

/// A transition log as columns (struct of arrays): row i is one transition
/// `(episode[i], state[i], action[i], reward[i], next_state[i], terminated[i], truncated[i])`.
/// Rows of one episode are contiguous and in time order; episode indices increase from one
/// episode to the next. `next_action` is optional (empty): the action the agent chose in
/// `next_state`, -1 where unknown or terminal. The spans do not own their data.
struct ExperienceColumns {
  std::span<const std::int64_t> episode;
  std::span<const std::int64_t> state;
  std::span<const std::int64_t> action;
  std::span<const double> reward;
  std::span<const std::int64_t> next_state;
  std::span<const std::uint8_t> terminated;   ///< 0 or 1
  std::span<const std::uint8_t> truncated;    ///< 0 or 1
  std::span<const std::int64_t> next_action;  ///< empty, or one entry per row (-1 = unknown)
  std::size_t size() const noexcept { return state.size(); }
};

/// An owning transition log (what the CSV reader and the recorder return).
struct LoggedExperience {
  std::vector<std::int64_t> episode, state, action, next_state, next_action;
  std::vector<double> reward;
  std::vector<std::uint8_t> terminated, truncated;
  /// Where each row came from when parsed from CSV (empty otherwise): the file name, the 1-based
  /// line of each row, and per row the 1-based character column of each of its eight fields in
  /// the order episode, state, action, reward, next_state, terminated, truncated, next_action.
  std::string source_name;
  std::vector<int> lines;
  std::vector<int> field_columns;
  /// Non-owning columns over this log (`next_action` included, even when empty).
  ExperienceColumns columns() const noexcept;
  std::size_t size() const noexcept { return state.size(); }
  /// Appends one row.
  void push_back(std::int64_t episode_index, const Transition& t, std::int64_t chosen_next_action);
};

/// Bad logged experience: `what()` reads "row R, column C: message" (R 0-based).
class ExperienceError : public Error {
 public:
  ExperienceError(std::size_t row, std::string column, const std::string& message);
  /// 0-based row of the offending transition.
  std::size_t row() const noexcept { return row_; }
  /// The column's name: episode, state, action, reward, next_state, terminated, truncated or next_action.
  const std::string& column() const noexcept { return column_; }

 private:
  std::size_t row_;
  std::string column_;
};

/// Checks a log before any work is done, and throws ExperienceError at the first problem:
/// columns of different lengths; a state or next state outside [0, num_states); an action outside
/// [0, num_actions); a next action outside [-1, num_actions); a reward that is not finite; a flag
/// other than 0/1; both flags set; an episode index that decreases or repeats after another
/// episode; a row that does not start where the previous row of its episode ended; a row after a
/// terminated or truncated row in the same episode. O(rows).
void validate_experience(const ExperienceColumns& log, int num_states, int num_actions);

/// Where the sources' learner view (Q values and epsilon) comes from during a replay.
enum class QSource {
  /// A `Sarsa` learner with the replay's `SarsaConfig`, updated on the logged stream. Its update
  /// for a row uses the next action a' the agent took: the row's `next_action` when given, else
  /// the action of the next row of the same episode, none at a terminal row, and the greedy action
  /// at s' (lowest id among ties) when an episode ends truncated without a recorded a'. When the
  /// log came from the library's own SARSA with the same configuration, this reproduces its Q
  /// bit for bit.
  replayed_sarsa,
  /// The caller passes its own Q table with every step (`observe(t, view)`).
  caller,
};

/// Feeds logged experience to sources, one step at a time or a whole log at once, and records
/// each source's subgoals after every episode.
///
/// In `QSource::replayed_sarsa` mode a step is held back until its next action is known (the next
/// step of the episode, `next_action`, or the episode's end), because the SARSA update and so
/// the view the sources see depend on it: `scores()` lag one step behind `observe` until then.
class ExperienceReplay {
 public:
  /// A replay over `num_states` x `num_actions` feeding `sources` (not owned; each must watch
  /// `num_states` states and `num_actions` actions). `sarsa` configures the replayed learner and,
  /// in caller mode, the epsilon the view reports by default (its schedule at the episode index).
  /// Throws ConfigError on a bad config or a source of another size.
  ExperienceReplay(int num_states, int num_actions, std::vector<SubgoalSource*> sources,
                   QSource q_source = QSource::replayed_sarsa, SarsaConfig sarsa = {});

  /// Starts an episode in `start`. In caller mode `q` is the caller's view (required).
  /// Throws Error when an episode is already open, std::out_of_range for a bad id.
  void begin_episode(StateId start, const QTableView* q = nullptr);
  /// One step. `next_action`: the action chosen in t.next_state, when known. In caller mode `q`
  /// is the caller's table after its update for this step (required). Throws Error outside an
  /// episode, after the episode's terminated/truncated step, or when t.state is not where the
  /// previous step ended; std::out_of_range for bad ids; ConfigError for a non-finite reward.
  void observe(const Transition& t, std::optional<ActionId> next_action = std::nullopt, const QTableView* q = nullptr);
  /// Ends the episode (flushing a held-back step) and lets every source recompute its subgoals.
  void end_episode();
  /// Replays a whole log (validated first; every episode in it is begun and ended). In caller
  /// mode `q` is a fixed row-major num_states x num_actions table used for every step, and
  /// `epsilon` (when given) replaces the schedule's. Throws ExperienceError before any work.
  void replay(const ExperienceColumns& log, std::span<const double> q = {},
              std::optional<double> epsilon = std::nullopt);

  /// True between begin_episode and end_episode.
  bool in_episode() const noexcept { return in_episode_; }
  /// Episodes ended so far.
  int episodes() const noexcept { return episodes_; }
  /// [source][episode]: subgoals and threshold after each ended episode.
  const std::vector<std::vector<SourceEpisode>>& history() const noexcept { return history_; }
  /// The replayed learner (replayed_sarsa mode; its table is all `initial_q` in caller mode).
  const Sarsa& learner() const noexcept { return learner_; }
  QSource q_source() const noexcept { return q_source_; }
  /// Back to the freshly constructed state; also resets the sources.
  void reset();

 private:
  void feed(const Transition& t, ActionId next_action);
  const QTableView& caller_view(const QTableView* q, const char* where);
  int num_states_;
  int num_actions_;
  std::vector<SubgoalSource*> sources_;
  QSource q_source_;
  Sarsa learner_;
  std::vector<std::vector<SourceEpisode>> history_;
  std::optional<Transition> pending_;
  std::optional<StateId> expected_state_;
  bool in_episode_ = false;
  bool ended_ = false;
  int episodes_ = 0;
};

/// Runs the library's SARSA on `env` exactly as one run of `subgoal detect` / `run_sweep` with
/// seed `seed` does (epsilon-greedy acting; `Rng(seed)`, a `Sarsa` with `config.sarsa`, the cap
/// `config.max_steps` or the map's, the experience protocol `config.experience`) and returns the
/// transitions with the next action the agent drew at each step (-1 at terminal steps), with the
/// rewards and terminations of the goal in force (multi-goal). Episode indices are 0-based. Throws ConfigError for
/// a bad config or free-energy acting (which needs a source).
LoggedExperience record_sarsa_experience(const GridWorld& env, const DetectionRunConfig& config, std::uint64_t seed);

/// Number of episodes in a log (distinct contiguous episode indices).
int count_episodes(const ExperienceColumns& log) noexcept;

/// Number of distinct states among the log's `state` and `next_state` columns: what a source
/// replaying it observes (SourceContext::max_observed_states). Precondition: the log is valid
/// for `num_states` (validate_experience). O(rows + num_states).
long long count_observed_states(const ExperienceColumns& log, int num_states);

/// The transitions whose `next_state` no action of `env` can lead to from `state` (through a wall,
/// between non-neighbours): the row indices, in log order. A slip only ever takes another
/// action's move, so the possible next states of s are those of deterministic_step(s, a) over
/// every action a. Precondition: the log is valid for `env` (validate_experience). O(rows x actions).
std::vector<std::size_t> impossible_moves(const ExperienceColumns& log, const GridWorld& env);

/// Parses a CSV transition log (docs/transitions-format.md): a header naming at least the seven
/// columns episode,state,action,reward,next_state,terminated,truncated (any order; optional
/// next_action; other columns rejected), then one row per transition; flags are 0/1 or
/// true/false. Throws ParseError naming `source_name`, the 1-based line and column.
/// Structural checks (ranges, episodes) are `validate_experience`'s.
LoggedExperience parse_transitions_csv(std::string_view text, const std::string& source_name);
/// `validate_experience` for a parsed CSV log, reporting a problem as a ParseError at the line and
/// column of the offending field, or of the whole file (line 0) when no line holds it (an empty log).
void validate_transitions_file(const LoggedExperience& log, int num_states, int num_actions);
/// Reads and parses a CSV transition log file. Throws ParseError naming the file when it cannot be
/// read (missing, a folder, not readable), holds a NUL byte (not text: `/dev/zero` is refused at
/// its first block, not read until memory runs out), does not fit in memory, or is malformed.
LoggedExperience load_transitions_csv(const std::string& path);
/// The log as CSV, in the format `parse_transitions_csv` reads (rewards printed round-trip exact).
std::string transitions_to_csv(const ExperienceColumns& log);

}  // namespace subgoal
