#include "subgoal/logged_experience.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <optional>

#include <fmt/format.h>

#include "experience_driver.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/io.hpp"
#include "subgoal/parse_number.hpp"

namespace subgoal {

ExperienceColumns LoggedExperience::columns() const noexcept {
  return {episode, state, action, reward, next_state, terminated, truncated, next_action};
}

void LoggedExperience::push_back(std::int64_t episode_index, const Transition& t, std::int64_t chosen_next_action) {
  episode.push_back(episode_index);
  state.push_back(t.state);
  action.push_back(t.action);
  reward.push_back(t.reward);
  next_state.push_back(t.next_state);
  terminated.push_back(t.terminated ? 1 : 0);
  truncated.push_back(t.truncated ? 1 : 0);
  next_action.push_back(chosen_next_action);
}

ExperienceError::ExperienceError(std::size_t row, std::string column, const std::string& message)
    : Error(fmt::format("row {}, column {}: {}", row, column, message)), row_(row), column_(std::move(column)) {}

void validate_experience(const ExperienceColumns& log, int num_states, int num_actions) {
  const std::size_t n = log.size();
  const auto check_length = [&](std::size_t size, const char* column) {
    if (size != n)
      throw ExperienceError(std::min(size, n), column, fmt::format("has {} entries, the state column has {}", size, n));
  };
  check_length(log.episode.size(), "episode");
  check_length(log.action.size(), "action");
  check_length(log.reward.size(), "reward");
  check_length(log.next_state.size(), "next_state");
  check_length(log.terminated.size(), "terminated");
  check_length(log.truncated.size(), "truncated");
  if (!log.next_action.empty()) check_length(log.next_action.size(), "next_action");
  const auto in_range = [](std::int64_t v, std::int64_t lo, std::int64_t hi) { return v >= lo && v < hi; };
  for (std::size_t i = 0; i < n; ++i) {
    if (!in_range(log.state[i], 0, num_states))
      throw ExperienceError(i, "state", fmt::format("{} is outside [0, {})", log.state[i], num_states));
    if (!in_range(log.next_state[i], 0, num_states))
      throw ExperienceError(i, "next_state", fmt::format("{} is outside [0, {})", log.next_state[i], num_states));
    if (!in_range(log.action[i], 0, num_actions))
      throw ExperienceError(i, "action", fmt::format("{} is outside [0, {})", log.action[i], num_actions));
    if (!log.next_action.empty() && !in_range(log.next_action[i], -1, num_actions))
      throw ExperienceError(
          i, "next_action",
          fmt::format("{} is outside [-1, {}) (-1 = unknown or terminal)", log.next_action[i], num_actions));
    if (!std::isfinite(log.reward[i]))
      throw ExperienceError(i, "reward", fmt::format("{} is not a finite number", log.reward[i]));
    if (log.terminated[i] > 1)
      throw ExperienceError(i, "terminated", fmt::format("{} is not 0 or 1", log.terminated[i]));
    if (log.truncated[i] > 1) throw ExperienceError(i, "truncated", fmt::format("{} is not 0 or 1", log.truncated[i]));
    if (log.terminated[i] && log.truncated[i])
      throw ExperienceError(i, "truncated", "a step cannot be both terminated and truncated");
    if (i == 0) continue;
    if (log.episode[i] < log.episode[i - 1])
      throw ExperienceError(i, "episode",
                            fmt::format("episode {} follows episode {}: rows of an episode must be contiguous and "
                                        "episodes in increasing order",
                                        log.episode[i], log.episode[i - 1]));
    if (log.episode[i] != log.episode[i - 1]) continue;
    if (log.terminated[i - 1] || log.truncated[i - 1])
      throw ExperienceError(i, "episode",
                            fmt::format("episode {} continues after its {} step in row {}", log.episode[i],
                                        log.terminated[i - 1] ? "terminated" : "truncated", i - 1));
    if (log.state[i] != log.next_state[i - 1])
      throw ExperienceError(i, "state",
                            fmt::format("{} is not where row {} of the same episode ended ({})", log.state[i], i - 1,
                                        log.next_state[i - 1]));
  }
}

ExperienceReplay::ExperienceReplay(int num_states, int num_actions, std::vector<SubgoalSource*> sources,
                                   QSource q_source, SarsaConfig sarsa)
    : num_states_(num_states),
      num_actions_(num_actions),
      sources_(std::move(sources)),
      q_source_(q_source),
      learner_(num_states, num_actions, sarsa),
      history_(sources_.size()) {
  sarsa.validate();
  for (const SubgoalSource* src : sources_) {
    if (!src) throw ConfigError("sources", "a source is missing (null)");
    if (src->num_states() != num_states || src->context().num_actions != num_actions)
      throw ConfigError("sources",
                        fmt::format("a source watches {} states and {} actions, the experience has {} and {}",
                                    src->num_states(), src->context().num_actions, num_states, num_actions));
  }
}

const QTableView& ExperienceReplay::caller_view(const QTableView* q, const char* where) {
  if (!q) throw ConfigError("q", fmt::format("{}: this replay takes the caller's Q table, and none was given", where));
  if (!q->values || q->num_states != num_states_ || q->num_actions != num_actions_)
    throw ConfigError("q", fmt::format("{}: the Q table must be {} x {} (got {} x {})", where, num_states_,
                                       num_actions_, q->num_states, q->num_actions));
  return *q;
}

void ExperienceReplay::begin_episode(StateId start, const QTableView* q) {
  if (in_episode_) throw Error("begin_episode: an episode is already open (call end_episode first)");
  if (start < 0 || start >= num_states_)
    throw std::out_of_range(fmt::format("start state {} outside [0, {})", start, num_states_));
  const QTableView* view = nullptr;
  if (q_source_ == QSource::caller) view = &caller_view(q, "begin_episode");
  learner_.begin_episode(start);
  const QTableView own = learner_.view();
  for (SubgoalSource* src : sources_) src->begin_episode(start, view ? *view : own);
  in_episode_ = true;
  ended_ = false;
  expected_state_ = start;
}

void ExperienceReplay::feed(const Transition& t, ActionId next_action) {
  learner_.learn(t, next_action);
  const QTableView view = learner_.view();
  for (SubgoalSource* src : sources_) src->observe(t, view);
}

void ExperienceReplay::observe(const Transition& t, std::optional<ActionId> next_action, const QTableView* q) {
  if (!in_episode_) throw Error("observe: no episode is open (call begin_episode first)");
  if (ended_) throw Error("observe: the episode already ended with a terminated or truncated step (call end_episode)");
  if (t.state < 0 || t.state >= num_states_)
    throw std::out_of_range(fmt::format("state {} outside [0, {})", t.state, num_states_));
  if (t.next_state < 0 || t.next_state >= num_states_)
    throw std::out_of_range(fmt::format("next state {} outside [0, {})", t.next_state, num_states_));
  if (t.action < 0 || t.action >= num_actions_)
    throw std::out_of_range(fmt::format("action {} outside [0, {})", t.action, num_actions_));
  if (next_action && (*next_action < -1 || *next_action >= num_actions_))
    throw std::out_of_range(fmt::format("next action {} outside [-1, {})", *next_action, num_actions_));
  if (!std::isfinite(t.reward)) throw ConfigError("reward", fmt::format("{} is not a finite number", t.reward));
  if (t.terminated && t.truncated) throw ConfigError("truncated", "a step cannot be both terminated and truncated");
  if (expected_state_ && t.state != *expected_state_)
    throw Error(fmt::format("observe: the step starts in state {}, but the previous step ended in {}", t.state,
                            *expected_state_));
  const QTableView* view = q_source_ == QSource::caller ? &caller_view(q, "observe") : nullptr;
  expected_state_ = t.next_state;
  ended_ = t.terminated || t.truncated;
  if (view) {
    for (SubgoalSource* src : sources_) src->observe(t, *view);
    return;
  }
  // The held-back step's a' is the action of this one (the agent took it in its s').
  if (pending_) {
    feed(*pending_, t.action);
    pending_.reset();
  }
  if (t.terminated)
    feed(t, no_action);
  else if (next_action && *next_action >= 0)
    feed(t, *next_action);
  else
    pending_ = t;
}

void ExperienceReplay::end_episode() {
  if (!in_episode_) throw Error("end_episode: no episode is open");
  if (pending_) {
    // The episode stopped without a recorded a' at s': bootstrap on the greedy action there.
    const auto row = learner_.view().row(pending_->next_state);
    ActionId greedy = 0;
    for (ActionId a = 1; a < num_actions_; ++a)
      if (row[static_cast<std::size_t>(a)] > row[static_cast<std::size_t>(greedy)]) greedy = a;
    feed(*pending_, greedy);
    pending_.reset();
  }
  learner_.end_episode();
  for (std::size_t k = 0; k < sources_.size(); ++k) {
    sources_[k]->end_episode();
    history_[k].push_back({sources_[k]->subgoals(), sources_[k]->threshold()});
  }
  in_episode_ = false;
  ended_ = false;
  expected_state_.reset();
  ++episodes_;
}

void ExperienceReplay::replay(const ExperienceColumns& log, std::span<const double> q, std::optional<double> epsilon) {
  if (in_episode_) throw Error("replay: an episode is open (call end_episode first)");
  validate_experience(log, num_states_, num_actions_);
  QTableView fixed{};
  if (q_source_ == QSource::caller) {
    if (q.size() != static_cast<std::size_t>(num_states_) * static_cast<std::size_t>(num_actions_))
      throw ConfigError("q", fmt::format("the Q table must have {} x {} = {} entries (got {})", num_states_,
                                         num_actions_, num_states_ * num_actions_, q.size()));
    for (double v : q)
      if (!std::isfinite(v)) throw ConfigError("q", "the Q table holds a value that is not finite");
    fixed = {q.data(), num_states_, num_actions_, 0.0};
  } else if (!q.empty()) {
    throw ConfigError("q", "this replay learns its own SARSA Q; a Q table can only be given in caller mode");
  }
  if (epsilon) require_in_range("epsilon", *epsilon, 0.0, 1.0);
  const std::size_t n = log.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 || log.episode[i] != log.episode[i - 1]) {
      if (i > 0) end_episode();
      fixed.epsilon = epsilon ? *epsilon : learner_.config().schedule.epsilon(learner_.episode());
      begin_episode(static_cast<StateId>(log.state[i]), &fixed);
    }
    const Transition t{static_cast<StateId>(log.state[i]),
                       static_cast<ActionId>(log.action[i]),
                       log.reward[i],
                       static_cast<StateId>(log.next_state[i]),
                       log.terminated[i] != 0,
                       log.truncated[i] != 0};
    std::optional<ActionId> next;
    if (!log.next_action.empty() && log.next_action[i] >= 0) next = static_cast<ActionId>(log.next_action[i]);
    observe(t, next, &fixed);
  }
  if (n > 0) end_episode();
}

void ExperienceReplay::reset() {
  learner_.reset();
  for (SubgoalSource* src : sources_) src->reset();
  for (auto& h : history_) h.clear();
  pending_.reset();
  expected_state_.reset();
  in_episode_ = false;
  ended_ = false;
  episodes_ = 0;
}

namespace {
/// Wraps the library's SARSA to log every transition with the next action the loop drew.
struct RecordingSarsa {
  Sarsa& inner;
  LoggedExperience& log;
  std::int64_t episode = 0;
  void begin_episode(StateId s) { inner.begin_episode(s); }
  ActionId act(StateId s, Rng& rng) { return inner.act(s, rng); }
  void learn(const Transition& t, ActionId next_action) {
    log.push_back(episode, t, next_action);
    inner.learn(t, next_action);
  }
  void end_episode() {
    inner.end_episode();
    ++episode;
  }
};
}  // namespace

LoggedExperience record_sarsa_experience(const GridWorld& env, const DetectionRunConfig& config, std::uint64_t seed) {
  config.validate();
  if (config.acting != ActingMode::epsilon_greedy)
    throw ConfigError("acting", "recording runs the epsilon-greedy SARSA agent only");
  // The same learner, generator and episode loop as one run of run_detection (sources draw no
  // random numbers from the run's generator, so the stream does not depend on them).
  // The protocol's episodes as run_detection drives them (experience_driver.hpp).
  Sarsa learner(env.num_states(), env.num_actions(), config.sarsa);
  Rng rng(seed);
  detail::ExperienceDriver<GridWorld> driver(env, config.experience, rng);
  learner.set_behaviour(driver.behaviour());
  LoggedExperience log;
  RecordingSarsa recorder{learner, log};
  const int cap = config.max_steps > 0 ? config.max_steps : default_episode_cap(env.map());
  for (int e = 0; e < config.episodes; ++e) driver.run(e, recorder, rng, cap);
  return log;
}

int count_episodes(const ExperienceColumns& log) noexcept {
  int episodes = 0;
  for (std::size_t i = 0; i < log.size(); ++i) episodes += i == 0 || log.episode[i] != log.episode[i - 1];
  return episodes;
}

long long count_observed_states(const ExperienceColumns& log, int num_states) {
  std::vector<bool> seen(static_cast<std::size_t>(num_states), false);
  long long distinct = 0;
  auto see = [&](std::int64_t s) {
    if (seen[static_cast<std::size_t>(s)]) return;
    seen[static_cast<std::size_t>(s)] = true;
    ++distinct;
  };
  for (std::size_t i = 0; i < log.size(); ++i) {
    see(log.state[i]);
    see(log.next_state[i]);
  }
  return distinct;
}

namespace {
constexpr std::array<std::string_view, 8> csv_columns = {"episode",    "state",      "action",    "reward",
                                                         "next_state", "terminated", "truncated", "next_action"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

struct Field {
  std::string_view text;
  int column;  // 1-based character column of the field's first character
};

std::vector<Field> split_fields(std::string_view line) {
  std::vector<Field> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    const std::string_view raw =
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    fields.push_back({trim(raw), static_cast<int>(start) + 1});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}
}  // namespace

LoggedExperience parse_transitions_csv(std::string_view text, const std::string& source_name) {
  LoggedExperience log;
  log.source_name = source_name;
  std::array<int, csv_columns.size()> index;
  index.fill(-1);
  int line_number = 0;
  std::size_t expected_fields = 0;
  bool header_seen = false;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = text.find('\n', pos);
    const std::string_view line = text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    pos = end == std::string_view::npos ? text.size() + 1 : end + 1;
    ++line_number;
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;  // blank lines and comments
    const std::vector<Field> fields = split_fields(line);
    if (!header_seen) {
      for (std::size_t f = 0; f < fields.size(); ++f) {
        std::size_t k = 0;
        while (k < csv_columns.size() && csv_columns[k] != fields[f].text) ++k;
        if (k == csv_columns.size())
          throw ParseError(source_name, line_number, fields[f].column,
                           fmt::format("unknown column '{}' (allowed: episode, state, action, reward, next_state, "
                                       "terminated, truncated, next_action)",
                                       fields[f].text));
        if (index[k] >= 0)
          throw ParseError(source_name, line_number, fields[f].column,
                           fmt::format("column '{}' appears twice", fields[f].text));
        index[k] = static_cast<int>(f);
      }
      for (std::size_t k = 0; k + 1 < csv_columns.size(); ++k)
        if (index[k] < 0)
          throw ParseError(source_name, line_number, 0,
                           fmt::format("the header lacks the required column '{}'", csv_columns[k]));
      expected_fields = fields.size();
      header_seen = true;
      continue;
    }
    if (fields.size() != expected_fields)
      throw ParseError(source_name, line_number, 0,
                       fmt::format("{} fields, the header has {}", fields.size(), expected_fields));
    const auto integer = [&](std::size_t k) -> std::int64_t {
      const Field& f = fields[static_cast<std::size_t>(index[k])];
      const std::optional<std::int64_t> value = parse_whole_number<std::int64_t>(f.text);
      if (!value)
        throw ParseError(source_name, line_number, f.column,
                         fmt::format("{}: '{}' is not an integer", csv_columns[k], f.text));
      return *value;
    };
    const auto flag = [&](std::size_t k) -> std::uint8_t {
      const Field& f = fields[static_cast<std::size_t>(index[k])];
      if (f.text == "1" || f.text == "true" || f.text == "True") return 1;
      if (f.text == "0" || f.text == "false" || f.text == "False") return 0;
      throw ParseError(source_name, line_number, f.column,
                       fmt::format("{}: '{}' is not a flag (0, 1, true or false)", csv_columns[k], f.text));
    };
    const Field& rf = fields[static_cast<std::size_t>(index[3])];
    const std::optional<double> parsed_reward = parse_whole_number<double>(rf.text);
    if (!parsed_reward || !std::isfinite(*parsed_reward))
      throw ParseError(source_name, line_number, rf.column,
                       fmt::format("reward: '{}' is not a finite number", rf.text));
    const double reward = *parsed_reward;
    log.episode.push_back(integer(0));
    log.state.push_back(integer(1));
    log.action.push_back(integer(2));
    log.reward.push_back(reward);
    log.next_state.push_back(integer(4));
    log.terminated.push_back(flag(5));
    log.truncated.push_back(flag(6));
    if (index[7] >= 0) log.next_action.push_back(integer(7));
    log.lines.push_back(line_number);
    for (std::size_t k = 0; k < csv_columns.size(); ++k)
      log.field_columns.push_back(index[k] >= 0 ? fields[static_cast<std::size_t>(index[k])].column : 0);
  }
  if (!header_seen) throw ParseError(source_name, line_number, 0, "no header line (the file is empty)");
  return log;
}

void validate_transitions_file(const LoggedExperience& log, int num_states, int num_actions) {
  if (log.size() == 0) throw ParseError(log.source_name, 0, 0, "the log holds no transition (no row after the header)");
  try {
    validate_experience(log.columns(), num_states, num_actions);
  } catch (const ExperienceError& e) {
    if (log.lines.size() != log.size()) throw;
    if (e.row() >= log.size()) throw ParseError(log.source_name, 0, 0, e.what());  // e.g. no transition at all
    std::size_t k = 0;
    while (k < csv_columns.size() && csv_columns[k] != e.column()) ++k;
    const int column = k < csv_columns.size() ? log.field_columns[e.row() * csv_columns.size() + k] : 0;
    const std::string what = e.what();
    // "row R, column C: message" -> "C: message" (the line and column say where).
    throw ParseError(log.source_name, log.lines[e.row()], column, e.column() + what.substr(what.find(':')));
  }
}

LoggedExperience load_transitions_csv(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ParseError(path, 0, 0, "is a folder, not a transition log");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, 0, fmt::format("cannot read the transition log: {}", std::strerror(errno)));
  std::string text;
  try {
    // Block by block, so that a stream that is not text (a NUL byte: /dev/zero) is refused at once.
    std::array<char, 1 << 16> block;
    while (in) {
      in.read(block.data(), static_cast<std::streamsize>(block.size()));
      const auto n = static_cast<std::size_t>(in.gcount());
      const auto* nul = static_cast<const char*>(std::memchr(block.data(), '\0', n));
      if (nul != nullptr)
        throw ParseError(path, 0, 0,
                         fmt::format("a NUL byte at offset {}: not a text file", text.size() + (nul - block.data())));
      text.append(block.data(), n);
    }
    if (in.bad()) throw ParseError(path, 0, 0, "cannot read the transition log: read failed");
    return parse_transitions_csv(text, path);
  } catch (const std::bad_alloc&) {
    throw ParseError(path, 0, 0, fmt::format("does not fit in memory ({} bytes read)", text.size()));
  }
}

std::vector<std::size_t> impossible_moves(const ExperienceColumns& log, const GridWorld& env) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto s = static_cast<StateId>(log.state[i]);
    const auto next = static_cast<StateId>(log.next_state[i]);
    bool possible = false;
    for (ActionId a = 0; a < env.num_actions() && !possible; ++a)
      possible = env.deterministic_step(s, a).next_state == next;
    if (!possible) rows.push_back(i);
  }
  return rows;
}

std::string transitions_to_csv(const ExperienceColumns& log) {
  const bool with_next = !log.next_action.empty();
  std::string out = "episode,state,action,reward,next_state,terminated,truncated";
  out += with_next ? ",next_action\n" : "\n";
  for (std::size_t i = 0; i < log.size(); ++i) {
    out += fmt::format("{},{},{},{},{},{},{}", log.episode[i], log.state[i], log.action[i], log.reward[i],
                       log.next_state[i], int(log.terminated[i]), int(log.truncated[i]));
    out += with_next ? fmt::format(",{}\n", log.next_action[i]) : "\n";
  }
  return out;
}

}  // namespace subgoal
