#include "subgoal/experiment.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "experience_driver.hpp"
#include "subgoal/error.hpp"

namespace subgoal {

void DetectionRunConfig::validate() const {
  if (episodes < 1 || episodes > 10'000'000)
    throw ConfigError("episodes", fmt::format("{} is outside [1, 10000000]", episodes));
  if (max_steps < 0 || max_steps > 100'000'000)
    throw ConfigError("max-steps", fmt::format("{} is outside [0, 100000000] (0 = the map's cap)", max_steps));
  sarsa.validate();
  experience.validate();
  if (experience.sets_behaviour() && acting != ActingMode::epsilon_greedy)
    throw ConfigError("experience", fmt::format("'{}' chooses the agent's actions itself: it needs acting "
                                                "epsilon-greedy (the default), not free-energy",
                                                experience_name(experience.kind)));
}

int default_episode_cap(const GridMap& map) {
  const int cap = map.episode_cap() > 0 ? map.episode_cap() : 100;
  return map.motion() == Motion::heading ? 2 * cap : cap;
}

int world_num_states(const GridMap& map) noexcept {
  return map.motion() == Motion::heading ? 4 * map.num_states() : map.num_states();
}

Cell state_cell(const GridMap& map, StateId s) noexcept {
  return map.cell(map.motion() == Motion::heading ? HeadingWorld::cell_of(s) : s);
}

World make_world(std::shared_ptr<const GridMap> map, GridWorldConfig config) {
  if (!map) throw Error("make_world: null map");
  if (map->motion() == Motion::heading) return HeadingWorld(std::move(map), config);
  return GridWorld(std::move(map), config);
}

World with_slip(const World& world, double slip, StartMode start) {
  return std::visit([&](const auto& w) -> World { return w.with_slip(slip, start); }, world);
}

int num_states(const World& world) noexcept {
  return std::visit([](const auto& w) { return w.num_states(); }, world);
}

const GridMap& map_of(const World& world) noexcept {
  return std::visit([](const auto& w) -> const GridMap& { return w.map(); }, world);
}

SourceContext source_context(const World& world, std::uint64_t seed) {
  if (const auto* heading = std::get_if<HeadingWorld>(&world)) {
    SourceContext context = graph_context(heading->neighbourhood(), heading->num_actions(), seed);
    context.truth_groups = heading->doorway_states();
    return context;
  }
  const GridWorld& grid = std::get<GridWorld>(world);
  return SourceContext{grid.map_ptr(), grid.num_actions(), seed};
}

namespace {
/// Adapts the sources and plain observers to the loop's observer hooks.
struct Fanout {
  std::span<SubgoalSource* const> sources;
  std::span<TransitionObserver* const> observers;
  void on_episode_begin(StateId s, const Sarsa& learner) {
    const QTableView view = learner.view();
    for (SubgoalSource* src : sources) src->begin_episode(s, view);
    for (TransitionObserver* o : observers) o->on_episode_begin(s);
  }
  void on_step(const Transition& t, const Sarsa& learner) {
    const QTableView view = learner.view();
    for (SubgoalSource* src : sources) src->observe(t, view);
    for (TransitionObserver* o : observers) o->on_step(t);
  }
  void on_episode_end(const EpisodeSummary&, const Sarsa&) {
    for (SubgoalSource* src : sources) src->end_episode();
    for (TransitionObserver* o : observers) o->on_episode_end();
  }
};

/// Restores the learner's own behaviour when a run ends, also by an exception.
struct BehaviourScope {
  Sarsa& learner;
  bool active;
  BehaviourScope(Sarsa& l, Sarsa::Behaviour behaviour) : learner(l), active(static_cast<bool>(behaviour)) {
    if (active) learner.set_behaviour(std::move(behaviour));
  }
  ~BehaviourScope() {
    if (active) learner.set_behaviour({});
  }
  BehaviourScope(const BehaviourScope&) = delete;
  BehaviourScope& operator=(const BehaviourScope&) = delete;
};

const ParamMap& params_of(const SourceParams& params, const std::string& name) {
  static const ParamMap none;
  const auto it = params.find(name);
  return it == params.end() ? none : it->second;
}
}  // namespace

Sarsa::Behaviour acting_behaviour(ActingMode acting, std::span<SubgoalSource* const> sources) {
  if (acting == ActingMode::epsilon_greedy) return {};
  for (SubgoalSource* src : sources)
    if (Sarsa::Behaviour policy = src->behaviour_policy()) return policy;
  throw ConfigError("acting", "acting mode 'free-energy' needs the free-energy source in the run");
}

namespace {
template <class Env>
std::vector<EpisodeRecord> run_detection_on(const Env& env, Sarsa& learner, std::span<SubgoalSource* const> sources,
                                            const DetectionRunConfig& config, Rng& rng, const DetectionHooks& hooks) {
  config.validate();
  if (learner.num_states() != env.num_states() || learner.num_actions() != env.num_actions())
    throw Error("run_detection: the learner's table does not match the environment");
  for (SubgoalSource* src : sources)
    if (src->num_states() != env.num_states()) throw Error("run_detection: a source watches another environment");
  // The protocol is set up first: multi-goal draws its goal list before the first episode.
  detail::ExperienceDriver<Env> driver(env, config.experience, rng);
  Sarsa::Behaviour chosen = driver.behaviour();
  if (chosen && hooks.behaviour)
    throw ConfigError("experience", fmt::format("'{}' chooses the agent's actions itself: the run was also given a "
                                                "behaviour policy",
                                                experience_name(config.experience.kind)));
  if (!chosen) chosen = hooks.behaviour ? hooks.behaviour : acting_behaviour(config.acting, sources);
  const BehaviourScope behaviour(learner, std::move(chosen));
  const int cap = config.max_steps > 0 ? config.max_steps : default_episode_cap(env.map());
  std::vector<EpisodeRecord> history;
  history.reserve(static_cast<std::size_t>(config.episodes));
  Fanout fanout{sources, hooks.observers};
  for (int e = 0; e < config.episodes; ++e) {
    EpisodeRecord record;
    record.epsilon = learner.config().schedule.epsilon(learner.episode());
    record.summary = driver.run(e, learner, rng, cap, fanout);
    record.sources.reserve(sources.size());
    for (SubgoalSource* src : sources) record.sources.push_back({src->subgoals(), src->threshold()});
    history.push_back(std::move(record));
    if (hooks.progress) hooks.progress(e + 1, config.episodes);
  }
  return history;
}
}  // namespace

std::vector<EpisodeRecord> run_detection(const GridWorld& env, Sarsa& learner, std::span<SubgoalSource* const> sources,
                                         const DetectionRunConfig& config, Rng& rng, const DetectionHooks& hooks) {
  return run_detection_on(env, learner, sources, config, rng, hooks);
}

std::vector<EpisodeRecord> run_detection(const HeadingWorld& env, Sarsa& learner,
                                         std::span<SubgoalSource* const> sources, const DetectionRunConfig& config,
                                         Rng& rng, const DetectionHooks& hooks) {
  return run_detection_on(env, learner, sources, config, rng, hooks);
}

long long observed_state_bound(const GridMap& map, const DetectionRunConfig& config) {
  const long long cap = config.max_steps > 0 ? config.max_steps : default_episode_cap(map);
  return std::min<long long>(world_num_states(map), static_cast<long long>(config.episodes) * (cap + 1));
}

void check_source_selection(const SourceRegistry& registry, std::span<const std::shared_ptr<const GridMap>> maps,
                            std::span<const std::string> names, const SourceParams& params, std::uint64_t seed,
                            const DetectionRunConfig* run) {
  for (const auto& map : maps) {
    SourceContext probe = source_context(make_world(map), seed);
    if (run != nullptr) probe.max_observed_states = observed_state_bound(*map, *run);
    for (const std::string& name : names) (void)registry.create(name, probe, params_of(params, name));
  }
  for (const auto& [name, values] : params)
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw ConfigError("param", fmt::format("parameters given for '{}', which is not among the sources", name));
}

NamedDetectionRun run_named_detection(const World& env, const SourceRegistry& registry,
                                      std::span<const std::string> names, const SourceParams& params,
                                      const DetectionRunConfig& config, std::uint64_t seed,
                                      std::span<TransitionObserver* const> observers) {
  SourceContext context = source_context(env, seed);
  NamedDetectionRun run{{}, Sarsa(num_states(env), context.num_actions, config.sarsa), {}};
  context.max_observed_states = observed_state_bound(map_of(env), config);
  std::vector<SubgoalSource*> pointers;
  for (const std::string& name : names) {
    run.sources.push_back(registry.create(name, context, params_of(params, name)));
    pointers.push_back(run.sources.back().get());
  }
  Rng rng(seed);
  run.episodes = std::visit(
      [&](const auto& world) {
        return run_detection(world, run.learner, pointers, config, rng, {{}, observers, {}});
      },
      env);
  return run;
}

}  // namespace subgoal
