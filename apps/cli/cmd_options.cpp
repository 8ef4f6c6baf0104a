// `subgoal options`: one detection run with the chosen sources, options built from each source's
// subgoals (and from the ground truth on request), written as JSON with a PNG per option.
#include "cli/cmd_options.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <ostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/command_run.hpp"
#include "cli/common.hpp"
#include "cli/output_set.hpp"
#include "cli/result_json.hpp"
#include "cli/run_options.hpp"
#include "cli/validate.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/figures/heatmap.hpp"
#include "subgoal/io.hpp"
#include "subgoal/options.hpp"
#include "subgoal/study/downstream.hpp"

namespace subgoal::cli {

namespace options_detail {

std::vector<std::string> registered_sources() { return all_sources().names(); }

std::map<std::string, ParamMap, std::less<>> source_params(const std::vector<std::string>& settings,
                                                           const std::vector<std::string>& sources) {
  return parse_source_params(settings, sources, registered_sources());
}

}  // namespace options_detail

namespace {

using namespace subgoal::options;

struct OptionsCommandOptions {
  std::string env;
  std::string map;
  std::string source = "free-energy";
  int episodes = DetectionRunConfig{}.episodes;
  std::uint64_t seed = 1;
  std::string schedule = "default";
  double discount = SarsaConfig{}.discount;
  double slip = GridWorldConfig{}.slip;
  std::string construction = std::string(option_construction_name(OptionBuildConfig{}.construction));
  std::string initiation = std::string(initiation_kind_name(OptionBuildConfig{}.initiation));
  int k = OptionBuildConfig{}.nearest_k;
  // Options handed to other agents do not know the task: planned on the map's dynamics alone.
  std::string policy = std::string(policy_mode_name(PolicyMode::task_independent));
  std::vector<std::string> params;
  std::string check;  // --check FILE: validate an options file instead of a run
  OutputFlags output = [] {
    OutputFlags flags;
    flags.formats = {"table", "json"};
    flags.threaded = false;
    return flags;
  }();

  template <class V>
  void visit(V& v) {
    v.text("env", env, "built-in environment or generated map name (see `subgoal list`)");
    v.text("map", map, "map file (format: docs/map-format.md)");
    v.text("source", source,
           "source names (comma-separated, or all); 'ground-truth' builds options from the map's bottlenecks");
    v.integer("episodes", episodes, ParamRange::closed(1, 10'000'000), "detection episodes");
    v.seed("seed", seed, "seed of the detection run");
    v.choice("schedule", schedule, schedule_names(), "detection SARSA schedule preset");
    v.real("discount", discount, ParamRange::closed(0, 1), "detection SARSA discount");
    v.real("slip", slip, ParamRange::closed(0, 1), "probability p that an action fails");
    v.choice("construction", construction, {"sutton-1999", "goal-excluding"},
             "option construction: sutton-1999 (options ignore the goal) or goal-excluding");
    v.choice("initiation", initiation, {"region", "nearest", "room"},
             "initiation sets: region, nearest (k states) or room (one option per room and subgoal)");
    v.integer("k", k, ParamRange::closed(1, 100'000), "k of --initiation nearest");
    v.choice("option-policy", policy, {"task-independent", "planned", "learned"},
             "task-independent (planned on the map's dynamics, blind to the goal), planned (exact for the map's own "
             "task) or learned (from the run's experience)");
    v.texts("param", params,
            "source parameter SOURCE.KEY=VALUE (KEY=VALUE with one source); repeatable; the keys: subgoal list "
            "--params SOURCE");
    v.text("check", check, "validate an options file (docs/options-format.md) and print what it holds; no run");
    output.visit(v);  // --out is required for a run
  }
};

/// One option on its map: the initiation set outlined, the value of the option's own policy
/// (pseudo-reward, exact on the model) as colour, greedy arrows, the subgoal dotted.
figures::Figure render_option(const GridMap& map, const Option& option, std::span<const double> value,
                              const std::string& title) {
  figures::GridHeatmap spec;
  spec.rows = map.rows();
  spec.cols = map.cols();
  const auto cells = static_cast<std::size_t>(map.rows() * map.cols());
  spec.wall.assign(cells, true);
  spec.value.assign(cells, std::numeric_limits<double>::quiet_NaN());
  spec.arrows.assign(cells, -1);
  for (StateId s = 0; s < map.num_states(); ++s) {
    const Cell c = map.cell(s);
    const auto k = static_cast<std::size_t>(c.row * map.cols() + c.col);
    spec.wall[k] = false;
    if (!option.can_start(s)) continue;
    spec.value[k] = value[static_cast<std::size_t>(s)];
    spec.highlight.push_back(c);
    const std::vector<ActionId> greedy = option.greedy_actions(s);
    spec.arrows[k] = greedy.size() == 1 && greedy[0] < 4 ? greedy[0] : 4;
  }
  spec.start = map.cell(map.start());
  spec.goal = map.cell(map.goal());
  for (const auto& group : map.bottleneck_groups())
    for (StateId s : group) spec.ground_truth.push_back(map.cell(s));
  if (option.subgoal() >= 0) spec.subgoals.push_back(map.cell(option.subgoal()));
  spec.title = title;
  spec.value_label = "option value (own pseudo-reward)";
  return figures::heatmap_figure(spec);
}

/// `subgoal options --check FILE`: loads an options file with every check of
/// `load_option_file` (docs/options-format.md) and prints what it holds. A file that cannot be
/// read or is not a valid version 2 file is bad input (exit 2).
int check_option_file(const std::string& path, Streams& io) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw ConfigError("check", fmt::format("'{}' is not a readable file", path));
  const OptionFile file = load_option_file(path);
  const GridMap& map = *file.map;
  io.out << fmt::format("{}: {} format_version {}, map {} ({} x {}, {} states, {} actions), slip {}\n", path,
                        option_format_name, file.format_version, map.name(), map.rows(), map.cols(), map.num_states(),
                        map.num_actions(),
                        std::isnan(file.info.slip) ? std::string("not recorded") : fmt::format("{}", file.info.slip));
  io.out << fmt::format("source {} (written by {}), {} options{}\n", file.info.provenance.name,
                        file.info.provenance.producer, file.options.num_extended(),
                        file.info.values.empty() ? "" : ", with values");
  std::vector<std::vector<std::string>> rows = {{"option", "subgoal", "|I|"}};
  for (OptionId id = file.options.num_actions(); id < file.options.size(); ++id) {
    const Option& option = file.options[id];
    const std::string subgoal =
        option.subgoal() >= 0 ? fmt::format("({},{})", map.cell(option.subgoal()).row, map.cell(option.subgoal()).col)
                              : std::string("-");
    rows.push_back({option.name(), subgoal, std::to_string(option.initiation_set().size())});
  }
  io.out << format_table(rows);
  return 0;
}

/// A parsed and checked `options` run.
struct OptionsPlan {
  std::shared_ptr<const GridMap> map;
  std::vector<std::string> labels;   ///< the option sets: sources and possibly the ground truth
  std::vector<std::string> sources;  ///< the labels that are sources
  std::vector<figures::Format> figure_formats;
  DetectionRunConfig detection;
  GridWorldConfig world;
  OptionBuildConfig build;
  PolicyMode policy = PolicyMode::task_independent;
  OptionPolicyConfig policy_config;
  SourceParams params;
};

OptionsPlan plan_options(const OptionsCommandOptions& o) {
  OptionsPlan plan;
  plan.map = resolve_map(o.env, o.map);
  require_compass_motion(*plan.map, "options");
  std::vector<std::string> allowed = options_detail::registered_sources();
  allowed.emplace_back(oracle_label);
  plan.labels = expand_list("source", o.source, allowed);
  for (const std::string& label : plan.labels)
    if (label != oracle_label) plan.sources.push_back(label);
  if (o.output.out.empty()) throw ConfigError("out", "an output directory is required: --out DIR");
  plan.figure_formats = figures::parse_formats(o.output.figure_format);
  plan.detection.episodes = o.episodes;
  plan.detection.sarsa.discount = o.discount;
  plan.detection.sarsa.schedule = Schedule::preset(o.schedule);
  plan.detection.validate();
  plan.world.slip = o.slip;
  plan.world.validate();
  plan.build.construction = parse_option_construction(o.construction);
  plan.build.initiation = parse_initiation_kind(o.initiation);
  plan.build.nearest_k = o.k;
  plan.build.validate();
  plan.policy = parse_policy_mode(o.policy);
  plan.params = options_detail::source_params(o.params, plan.sources);
  return plan;
}

/// One option set: from a source's subgoals (or the ground truth), with each option's values.
struct Built {
  std::string label;
  SubgoalList subgoals;
  BuiltOptions options;
  std::vector<std::vector<double>> values;   // per subgoal option: value of its own policy
  std::vector<std::vector<double>> optimum;  // per subgoal option: planned value
  std::vector<std::vector<double>> greedy;   // per subgoal option: the values its policy is greedy on
};

/// The detection run, then an option set per label with its policies learned or planned.
std::vector<Built> build_option_sets(const OptionsPlan& plan, const GridWorld& env, std::uint64_t seed) {
  const GridMap* map = plan.map.get();
  const std::vector<std::string>& sources = plan.sources;
  ExperienceRecorder recorder(env.num_states());
  TransitionObserver* observers[] = {&recorder};
  const NamedDetectionRun detected =
      run_named_detection(env, all_sources(), sources, plan.params, plan.detection, seed, observers);
  std::vector<Built> all;
  for (const std::string& label : plan.labels) {
    Built b{label, {}, build_options({}, recorder.counts(), map->goal(), env.num_actions(), plan.build), {}, {}, {}};
    if (label == oracle_label) {
      b.subgoals = oracle_subgoals(env);
    } else {
      const auto it = std::find(sources.begin(), sources.end(), label);
      b.subgoals = detected.sources[static_cast<std::size_t>(it - sources.begin())]->subgoals();
    }
    b.options = build_options(b.subgoals, recorder.counts(), map->goal(), env.num_actions(), plan.build);
    OptionSet planned = b.options.options;
    // Task-independent options are planned and valued on the dynamics without the goal, the
    // others on the map's own task.
    const bool independent = plan.policy == PolicyMode::task_independent;
    const TaskIndependentModel dynamics(env);
    b.optimum = independent ? plan_option_policies(dynamics, planned, plan.policy_config)
                            : plan_option_policies(env, planned, plan.policy_config);
    if (plan.policy == PolicyMode::learned) {
      const OptionPolicyLearner learned =
          learn_option_policies(b.options.options, recorder.transitions(), plan.policy_config);
      for (OptionId id = env.num_actions(); id < b.options.options.size(); ++id) {
        std::vector<double> v(static_cast<std::size_t>(env.num_states()));
        for (StateId s = 0; s < env.num_states(); ++s) {
          double best = learned.q(id, s, 0);
          for (ActionId a = 1; a < env.num_actions(); ++a) best = std::max(best, learned.q(id, s, a));
          v[static_cast<std::size_t>(s)] = best;  // V_o(s) = max_a Q_o(s, a) of the learner
        }
        b.greedy.push_back(std::move(v));
      }
    } else {
      b.options.options = planned;
      b.greedy = b.optimum;
    }
    for (OptionId id = env.num_actions(); id < b.options.options.size(); ++id)
      b.values.push_back(independent ? option_policy_values(dynamics, b.options.options[id], plan.policy_config)
                                     : option_policy_values(env, b.options.options[id], plan.policy_config));
    all.push_back(std::move(b));
  }
  return all;
}

/// The run's configuration (options.json and the manifest).
nlohmann::json options_config_json(const OptionsPlan& plan, const OptionsCommandOptions& o) {
  nlohmann::json config = {{"env", plan.map->name()},
                           {"map_text", plan.map->to_text()},
                           {"sources", plan.labels},
                           {"source_params", source_params_json(plan.params)},
                           {"episodes", plan.detection.episodes},
                           {"seed", o.seed},
                           {"schedule", o.schedule},
                           {"discount", plan.detection.sarsa.discount},
                           {"slip", plan.world.slip},
                           {"construction", std::string(option_construction_name(plan.build.construction))},
                           {"initiation", std::string(initiation_kind_name(plan.build.initiation))},
                           {"k", plan.build.nearest_k},
                           {"option_policy", std::string(policy_mode_name(plan.policy))},
                           {"option_discount", plan.policy_config.discount},
                           {"option_learning_rate", plan.policy_config.learning_rate},
                           {"replay_passes", plan.policy_config.replay_passes}};
  return config;
}

/// The self-contained export of one option set (docs/options-format.md): the dynamics, the source
/// and the settings.
OptionExportInfo export_info(const OptionsPlan& plan, const OptionsCommandOptions& o, const Built& b) {
  OptionExportInfo info;
  info.slip = o.slip;
  info.provenance.producer = "subgoal options";
  info.provenance.name = b.label;
  if (const auto p = plan.params.find(b.label); p != plan.params.end()) info.provenance.parameters = p->second;
  const OptionPolicyConfig& policy_config = plan.policy_config;
  info.provenance.settings = {{"episodes", std::to_string(o.episodes)},
                              {"seed", std::to_string(o.seed)},
                              {"schedule", o.schedule},
                              {"discount", fmt::format("{}", o.discount)},
                              {"construction", o.construction},
                              {"initiation", o.initiation},
                              {"k", std::to_string(o.k)},
                              {"option_policy", o.policy},
                              {"option_discount", fmt::format("{}", policy_config.discount)},
                              {"option_learning_rate", fmt::format("{}", policy_config.learning_rate)},
                              {"replay_passes", std::to_string(policy_config.replay_passes)}};
  info.values = b.greedy;
  return info;
}

/// What the export reports: options.json's per-source summary, the console rows, the figures to draw.
struct OptionsSummary {
  nlohmann::json sources = nlohmann::json::array();
  std::vector<std::vector<std::string>> rows;
  std::vector<std::pair<std::string, std::function<figures::Figure()>>> drawings;  // drawn after the results
};

/// Writes each option set's file and summarises it: sizes, policy values against the planned
/// optimum, and reach rates (share of starts that end at the subgoal, exact on the model) at slip 0
/// and at the run's slip.
OptionsSummary export_option_sets(const OptionsPlan& plan, const OptionsCommandOptions& o, const GridWorld& env,
                                  const std::vector<Built>& all, OutputSet& output) {
  const std::shared_ptr<const GridMap>& map = plan.map;
  OptionsSummary out;
  out.rows = {{"source", "subgoals", "options", "skipped (goal)", "skipped (unreached)", "mean |I|",
               "policy value vs planned", "min reach (slip 0)", fmt::format("min reach (slip {})", o.slip)}};
  GridWorldConfig slip_free = plan.world;
  slip_free.slip = 0.0;
  const GridWorld env_slip_free(map, slip_free);
  const bool has_png = std::find(plan.figure_formats.begin(), plan.figure_formats.end(), figures::Format::png) !=
                       plan.figure_formats.end();
  for (const Built& b : all) {
    const OptionSet& set = b.options.options;
    save_options(output.path(fmt::format("options-{}.json", b.label)), set, *map, export_info(plan, o, b));
    output.make_folder(b.label);
    double size = 0.0, ratio = 0.0;
    double min_reach_slip_free = 1.0, min_reach = 1.0;
    int counted = 0;
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < b.values.size(); ++i) {
      const Option& option = set[set.num_actions() + static_cast<int>(i)];
      double option_ratio = 0.0;
      for (StateId s : option.initiation_set()) {
        const double best = b.optimum[i][static_cast<std::size_t>(s)];
        option_ratio += best > 0.0 ? b.values[i][static_cast<std::size_t>(s)] / best : 1.0;
      }
      option_ratio /= static_cast<double>(option.initiation_set().size());
      size += static_cast<double>(option.initiation_set().size());
      ratio += option_ratio;
      ++counted;
      const double reach_slip_free = option_reach_rate(env_slip_free, option);
      const double reach = option_reach_rate(env, option);
      min_reach_slip_free = std::min(min_reach_slip_free, reach_slip_free);
      min_reach = std::min(min_reach, reach);
      const Cell g = map->cell(option.subgoal());
      const std::string stem = fmt::format("{}/option-{}-r{}c{}", b.label, i, g.row, g.col);
      out.drawings.push_back({stem, [&map, &option, &b, i, g] {
                                return render_option(*map, option, b.values[i],
                                                     fmt::format("{}: option to ({},{}), |I| = {}", b.label, g.row,
                                                                 g.col, option.initiation_set().size()));
                              }});
      list.push_back({{"name", option.name()},
                      {"subgoal", {g.row, g.col}},
                      {"initiation_size", option.initiation_set().size()},
                      {"value_vs_planned", option_ratio},
                      {"reach_rate_slip0", reach_slip_free},
                      {"reach_rate", reach},
                      {"png", has_png ? stem + ".png" : std::string()}});
    }
    out.sources.push_back({{"source", b.label},
                           {"subgoals", cells_json(*map, b.subgoals)},
                           {"built", cells_json(*map, b.options.built)},
                           {"skipped_goal", cells_json(*map, b.options.skipped_goal)},
                           {"skipped_unreached", cells_json(*map, b.options.skipped_empty)},
                           {"file", fmt::format("options-{}.json", b.label)},
                           {"options", list}});
    out.rows.push_back({b.label, std::to_string(b.subgoals.size()), std::to_string(counted),
                        std::to_string(b.options.skipped_goal.size()), std::to_string(b.options.skipped_empty.size()),
                        counted ? fmt::format("{:.1f}", size / counted) : "-",
                        counted ? fmt::format("{:.0f}%", 100.0 * ratio / counted) : "-",
                        counted ? fmt::format("{:.1f}%", 100.0 * min_reach_slip_free) : "-",
                        counted ? fmt::format("{:.1f}%", 100.0 * min_reach) : "-"});
  }
  return out;
}

int run_options(const OptionsCommandOptions& o, Streams& io, const CLI::App&) {
  if (!o.check.empty()) {
    if (!o.output.out.empty()) throw ConfigError("check", "--check validates a file and writes nothing: drop --out");
    return check_option_file(o.check, io);
  }
  // Everything is parsed and checked before any work or output.
  const OptionsPlan plan = plan_options(o);
  note_fast_kernel_fallback(source_params_json(plan.params), io.err);
  CommandRun run({"options", &o.output, false, false, {}, [] { return std::string(); }}, io);
  OutputSet& output = *run.output();
  const GridWorld env(plan.map, plan.world);
  const std::vector<Built> all = build_option_sets(plan, env, o.seed);

  // Outputs: everything is computed; now write, each file atomically.
  const nlohmann::json config = options_config_json(plan, o);
  OptionsSummary summary = export_option_sets(plan, o, env, all, output);
  const nlohmann::json doc = {{"command", "options"}, {"config", config}, {"sources", summary.sources}};
  output.write("options.json", doc.dump(1) + "\n");
  output.write("manifest.json", make_manifest("options", io.argv, config).dump(1) + "\n");
  // Figures after the results, so a figure that cannot be drawn loses nothing else.
  for (const auto& [stem, draw] : summary.drawings) output.write_figure(stem, draw, plan.figure_formats);
  const int code = run.commit(nullptr, 0);

  if (o.output.format == "json") {
    io.out << doc.dump(1) << "\n";
    return code;
  }
  io.out << fmt::format(
      "options on {} after {} detection episodes (seed {}, p = {}, construction {}, initiation {}, policies {})\n",
      plan.map->name(), o.episodes, o.seed, o.slip, o.construction, o.initiation, o.policy);
  io.out << format_table(summary.rows);
  io.out << fmt::format(
      "wrote {}/options-<source>.json, one figure per option in {}/<source>/, options.json, manifest.json\n",
      o.output.out, o.output.out);
  return code;
}

}  // namespace

Command make_options_command() {
  return listed_command<OptionsCommandOptions>(
      "options", "detect subgoals, build options from them and export the options (JSON + PNG per option)",
      run_options);
}

}  // namespace subgoal::cli
