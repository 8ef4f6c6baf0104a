#include "subgoal/source.hpp"

#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "subgoal/error.hpp"
#include "subgoal/state_graph.hpp"

namespace subgoal {

SubgoalSource::SubgoalSource(const SourceContext& context, PostprocessConfig postprocess)
    : context_(context), postprocess_(postprocess) {
  if (!context_.map && !context_.graph) throw Error("SubgoalSource: the context has neither a map nor a state graph");
  if (!context_.map && !is_state_graph(*context_.graph))
    throw ConfigError("edges", "the context's graph is not a state graph (make_state_graph)");
  if (context_.num_actions < 1) throw ConfigError("num-actions", "must be at least 1");
  postprocess_.validate();
}

SubgoalSource::~SubgoalSource() = default;

namespace {
void check_state(StateId s, int n, const char* what) {
  if (s < 0 || s >= n) throw std::out_of_range(fmt::format("{} {} outside [0, {})", what, s, n));
}
}  // namespace

void SubgoalSource::begin_episode(StateId start, const QTableView& learner) {
  check_state(start, num_states(), "start state");
  do_begin_episode(start, learner);
}

void SubgoalSource::observe(const Transition& t, const QTableView& learner) {
  check_state(t.state, num_states(), "state");
  check_state(t.next_state, num_states(), "next state");
  if (t.action < 0 || t.action >= context_.num_actions)
    throw std::out_of_range(fmt::format("action {} outside [0, {})", t.action, context_.num_actions));
  do_observe(t, learner);
}

void SubgoalSource::end_episode() {
  do_end_episode();
  detection_ = do_detect();
}

void SubgoalSource::reset() {
  do_reset();
  detection_ = {};
}

Detection SubgoalSource::default_detection(std::span<const double> scores) const {
  if (!context_.map) return detect_subgoals(scores, *context_.graph, postprocess_);  // NMS over hops
  const GridMap& m = *context_.map;
  return detect_subgoals(scores, m.cells(), m.rows(), m.cols(), postprocess_);
}

const GridMap& SubgoalSource::map(std::string_view what) const {
  if (!context_.map)
    throw ConfigError("map", fmt::format("this source needs a grid map for {}; the environment is given only as a "
                                         "state graph (num_states, num_actions, edges)",
                                         what));
  return *context_.map;
}

SourceContext graph_context(std::shared_ptr<const CompactGraph> graph, int num_actions, std::uint64_t seed) {
  if (!graph || !is_state_graph(*graph))
    throw ConfigError("edges", "not a state graph: build it with make_state_graph(num_states, edges)");
  SourceContext c;
  c.num_actions = num_actions;
  c.seed = seed;
  c.graph = std::move(graph);
  return c;
}

void SourceRegistry::add(SourceInfo info) {
  if (contains(info.name)) throw Error(fmt::format("source '{}' is registered twice", info.name));
  entries_.push_back(std::move(info));
}

bool SourceRegistry::contains(std::string_view name) const noexcept {
  for (const auto& e : entries_)
    if (e.name == name) return true;
  return false;
}

const SourceInfo& SourceRegistry::find(std::string_view name) const {
  std::vector<std::string_view> names;
  for (const auto& e : entries_) {
    if (e.name == name) return e;
    names.push_back(e.name);
  }
  throw ConfigError("source", fmt::format("unknown source '{}' (known: {})", name, fmt::join(names, ", ")));
}

std::vector<std::string> SourceRegistry::names() const {
  std::vector<std::string> names;
  names.reserve(entries_.size());
  for (const auto& e : entries_) names.push_back(e.name);
  return names;
}

std::unique_ptr<SubgoalSource> SourceRegistry::create(std::string_view name, const SourceContext& context,
                                                      const ParamMap& params) const {
  return find(name).factory(context, params);
}

}  // namespace subgoal
