// `subgoal continuous`: the paper's continuous experiment (Figure 7 environment, Algorithm 2,
// Figure 10). Parse into a ContinuousExperimentConfig, validate everything before any output,
// run (in parallel), then format and write the report.
#include "cli/cmd_continuous.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <sstream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "cli/command_run.hpp"
#include "cli/common.hpp"
#include "cli/figures.hpp"
#include "cli/output_set.hpp"
#include "cli/result_json.hpp"
#include "cli/run_options.hpp"
#include "cli/validate.hpp"
#include "subgoal/error.hpp"
#include "subgoal/figures/grid.hpp"
#include "subgoal/figures/line_plot.hpp"
#include "subgoal/io.hpp"
#include "subgoal/study/continuous_experiment.hpp"

namespace subgoal::cli {

using namespace subgoal::continuous;

namespace {

struct ContinuousOptions {
  ContinuousExperimentConfig config;  // the numeric settings: their defaults are the library's
  std::string geometry;
  std::string hidden = "64,64";
  std::string optimizer = "adam";
  std::string loss = "huber";
  std::string statistic = "model-changes";
  std::string checkpoints;  // empty: every 10 episodes and the last
  std::string radii = "0.1,0.2,0.3";
  std::string nms = "local-max";
  OutputFlags output;

  template <class V>
  void visit(V& v) {
    ContinuousExperimentConfig& c = config;
    constexpr double unbounded = std::numeric_limits<double>::infinity();
    v.integer("episodes", c.episodes, ParamRange::closed(1, 100'000), "episodes per run");
    v.integer("runs", c.runs, ParamRange::closed(1, 10'000), "independent runs; run r uses seed + r");
    v.seed("seed", c.seed, "base seed");
    v.real("slip", c.env.slip, ParamRange::closed(0, 1), "probability p that an action fails");
    v.integer("max-steps", c.max_steps, ParamRange::closed(1, 1'000'000), "time limit per episode (a truncation)");
    v.text("geometry", geometry, "geometry JSON file (default: continuous-two-rooms-v1; format: docs/continuous.md)");
    // DQN.
    v.text("hidden", hidden, "hidden layer widths, comma-separated, each in [1, 4096]");
    v.real("dropout", c.dqn.dropout, ParamRange::closed(0, 0.9), "dropout rate before the hidden and output layers");
    v.real("input-dropout", c.dqn.input_dropout, ParamRange::closed(0, 0.9), "dropout rate before the first layer");
    v.real("discount", c.dqn.discount, ParamRange::closed(0, 1), "gamma");
    v.integer("n-step", c.dqn.n_step, ParamRange::closed(1, 100), "n of the n-step targets (1 = plain DQN)");
    v.choice("optimizer", optimizer, {"adam", "sgd"}, "the optimiser");
    v.real("learning-rate", c.dqn.optimizer.learning_rate, ParamRange::open_closed(0, 1), "optimiser step size");
    v.choice("loss", loss, {"huber", "mse"}, "the TD loss");
    v.integer("batch-size", c.dqn.batch_size, ParamRange::closed(1, 4096), "minibatch size");
    v.integer("replay-capacity", c.dqn.replay_capacity, ParamRange::closed(1, 10'000'000), "replay buffer size");
    v.integer("learning-starts", c.dqn.learning_starts, ParamRange::closed(1, 1'000'000'000),
              "transitions before the first update");
    v.integer("target-update-episodes", c.dqn.target_update_episodes, ParamRange::closed(1, 1'000'000),
              "target network period in episodes");
    v.real("epsilon", c.dqn.epsilon0, ParamRange::closed(0, 1), "initial epsilon");
    v.real("epsilon-decay", c.dqn.epsilon_decay, ParamRange::closed(0, 1e3),
           "epsilon(e) = max(min, epsilon exp(-decay e))");
    v.real("min-epsilon", c.dqn.min_epsilon, ParamRange::closed(0, 1), "epsilon floor");
    // Detector.
    v.real("alpha", c.detector.alpha, ParamRange::open(0, unbounded), "free-energy alpha (eqs. 6-7)");
    v.real("beta", c.detector.beta, ParamRange::open(0, unbounded), "free-energy beta (eqs. 6-8)");
    v.real("aggregation-radius", c.detector.aggregation_radius, ParamRange::open(0, unbounded),
           "L: neighbours within this distance");
    v.integer("neighbours", c.detector.neighbours, ParamRange::closed(1, 256), "K sampled neighbour states");
    v.real("count-radius", c.detector.count_radius, ParamRange::open(0, unbounded),
           "replay counts within this distance of a neighbour");
    v.integer("dropout-passes", c.detector.dropout_passes, ParamRange::closed(1, 4096),
              "N Monte-Carlo dropout passes (eq. 15)");
    v.choice("statistic", statistic, {"model-changes", "margin", "aliasing"},
             "what the maps and shares measure: model-changes (Algorithm 2), or the free-energy variants' margin or "
             "aliasing (docs/continuous.md)");
    v.boolean("exclude-goal", c.exclude_goal,
              "with a statistic: 0 within the aggregation radius of the goal once it is reached");
    v.integer("min-visits", c.min_visits, ParamRange::closed(1, 1'000'000),
              "with a statistic: evaluated states a bin needs before its mean counts");
    // Scoring.
    v.text("checkpoints", checkpoints,
           "episodes with a heatmap and scores, increasing, each in [1, episodes] (default: every 10 and the last)");
    v.real("bin-size", c.bin_size, ParamRange::open(0, unbounded), "heatmap bin side");
    v.text("radii", radii, "doorway radii for the concentration measure, each > 0");
    v.integer("nms-radius", c.postprocess.nms_radius, ParamRange::closed(0, 1000), "NMS radius in bins");
    v.choice("nms", nms, {"local-max", "greedy"}, "local-max or greedy");
    output.visit(v);
  }
};

// Library parameter names use '_', flags use '-': report the flag the user typed.
[[noreturn]] void rethrow_as_flag(const ConfigError& e) {
  std::string name = e.parameter();
  const std::string what = e.what();
  const std::string message = what.size() > name.size() + 2 ? what.substr(name.size() + 2) : what;
  if (name.rfind("geometry.", 0) != 0) std::replace(name.begin(), name.end(), '_', '-');
  if (name == "epsilon0") name = "epsilon";
  throw ConfigError(name, message);
}

std::vector<int> parse_int_list(const std::string& parameter, const std::string& text, int lo, int hi) {
  std::vector<int> out;
  for (const double v : parse_real_list(parameter, text, lo, hi)) {
    if (v != std::floor(v))
      throw ConfigError(parameter, fmt::format("{} is not an integer (allowed range [{}, {}])", v, lo, hi));
    out.push_back(static_cast<int>(v));
  }
  return out;
}

std::vector<double> rect_values(const nlohmann::json& v, const std::string& key) {
  if (!v.is_array() || v.size() != 4)
    throw ConfigError("geometry", fmt::format("'{}': a rectangle is [x0, y0, x1, y1]", key));
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number()) throw ConfigError("geometry", fmt::format("'{}': coordinates must be numbers", key));
    out.push_back(x.get<double>());
  }
  return out;
}

Rect rect_from(const nlohmann::json& v, const std::string& key) {
  const auto r = rect_values(v, key);
  return Rect{r[0], r[1], r[2], r[3]};
}

Vec2 point_from(const nlohmann::json& v, const std::string& key) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw ConfigError("geometry", fmt::format("'{}': a point is [x, y]", key));
  return Vec2{v[0].get<double>(), v[1].get<double>()};
}

const nlohmann::json& required(const nlohmann::json& doc, const char* key) {
  if (!doc.contains(key)) throw ConfigError("geometry", fmt::format("missing key '{}'", key));
  return doc.at(key);
}

const nlohmann::json& list_at(const nlohmann::json& doc, const char* key) {
  static const nlohmann::json empty = nlohmann::json::array();
  if (!doc.contains(key)) return empty;
  if (!doc.at(key).is_array()) throw ConfigError("geometry", fmt::format("'{}' must be a list", key));
  return doc.at(key);
}

std::string fixed(double v, int digits = 3) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "n/a"; }

nlohmann::json score_json(const DetectionScore& s) {
  return {
      {"detected", s.detected}, {"correct", s.correct}, {"precision", s.precision}, {"recall", s.recall}, {"f1", s.f1}};
}

nlohmann::json cells_json(const BinGrid& bins, const std::vector<Cell>& cells) {
  nlohmann::json out = nlohmann::json::array();
  for (const Cell c : cells) {
    const Rect r = bins.rect(c);
    out.push_back({{"row", c.row}, {"col", c.col}, {"x0", r.x0}, {"y0", r.y0}, {"x1", r.x1}, {"y1", r.y1}});
  }
  return out;
}

nlohmann::json config_json(const ContinuousExperimentConfig& c) {
  const DqnConfig& d = c.dqn;
  const ContinuousDetectorConfig& m = c.detector;
  return {{"geometry", geometry_to_json(c.geometry)},
          {"env",
           {{"slip", c.env.slip},
            {"step_length", c.env.step_length},
            {"step_reward", c.env.step_reward},
            {"goal_reward", c.env.goal_reward},
            {"wall_reward", c.env.wall_reward}}},
          {"dqn",
           {{"hidden", d.hidden},
            {"dropout", d.dropout},
            {"input_dropout", d.input_dropout},
            {"discount", d.discount},
            {"n_step", d.n_step},
            {"optimizer", std::string(optimizer_name(d.optimizer.kind))},
            {"learning_rate", d.optimizer.learning_rate},
            {"loss", std::string(loss_name(d.loss))},
            {"huber_delta", d.huber_delta},
            {"batch_size", d.batch_size},
            {"replay_capacity", d.replay_capacity},
            {"learning_starts", d.learning_starts},
            {"train_every", d.train_every},
            {"target_update_episodes", d.target_update_episodes},
            {"epsilon0", d.epsilon0},
            {"epsilon_decay", d.epsilon_decay},
            {"min_epsilon", d.min_epsilon},
            {"index_cell_size", d.index_cell_size}}},
          {"detector",
           {{"alpha", m.alpha},
            {"beta", m.beta},
            {"aggregation_radius", m.aggregation_radius},
            {"neighbours", m.neighbours},
            {"count_radius", m.count_radius},
            {"dropout_passes", m.dropout_passes},
            {"tie_tolerance", m.tie_tolerance}}},
          {"episodes", c.episodes},
          {"max_steps", c.max_steps},
          {"runs", c.runs},
          {"seed", c.seed},
          {"run_seeds", "seed + r for run r"},
          {"checkpoints", c.checkpoints},
          {"bin_size", c.bin_size},
          {"radii", c.radii},
          {"postprocess",
           {{"nms_radius", c.postprocess.nms_radius},
            {"nms", c.postprocess.nms == NmsMode::local_maximum ? "local-max" : "greedy"},
            {"otsu", c.postprocess.use_otsu}}},
          {"threads", c.threads}};
}

// config_json plus the statistic's settings, which appear only when a statistic is chosen so that
// the default command writes exactly what it wrote before the option existed.
nlohmann::json full_config_json(const ContinuousExperimentConfig& c) {
  nlohmann::json j = config_json(c);
  if (c.detector.statistic != ContinuousStatistic::model_changes) {
    j["detector"]["statistic"] = std::string(statistic_name(c.detector.statistic));
    j["exclude_goal"] = c.exclude_goal;
    j["min_visits"] = c.min_visits;
  }
  return j;
}

nlohmann::json report_json(const ContinuousReport& rep) {
  const ContinuousExperimentConfig& c = rep.config;
  nlohmann::json doc = {{"command", "continuous"}, {"config", full_config_json(c)}, {"seconds", rep.seconds}};
  doc["bins"] = {{"bin_size", rep.bins.bin_size},
                 {"rows", rep.bins.rows},
                 {"cols", rep.bins.cols},
                 {"layout", "row 0 is the top (largest y)"}};
  doc["doorway_bins"] = nlohmann::json::array();
  for (const auto& group : rep.doorway_bins) doc["doorway_bins"].push_back(cells_json(rep.bins, group));
  doc["area_share"] = nlohmann::json::array();
  for (std::size_t k = 0; k < c.radii.size(); ++k)
    doc["area_share"].push_back({{"radius", c.radii[k]}, {"share", rep.area_share[k]}});
  doc["checkpoints"] = nlohmann::json::array();
  for (const CheckpointSummary& cs : rep.checkpoints) {
    nlohmann::json conc = nlohmann::json::array();
    for (std::size_t k = 0; k < c.radii.size(); ++k)
      conc.push_back({{"radius", c.radii[k]},
                      {"mass_share", interval_json(cs.mass_share[k])},
                      {"visit_share", interval_json(cs.visit_share[k])},
                      {"area_share", rep.area_share[k]}});
    doc["checkpoints"].push_back({{"episode", cs.episode},
                                  {"events", interval_json(cs.events)},
                                  {"concentration", conc},
                                  {"detected", interval_json(cs.detected)},
                                  {"precision_r0", interval_json(cs.precision_exact)},
                                  {"recall_r0", interval_json(cs.recall_exact)},
                                  {"precision_r1", interval_json(cs.precision_near)},
                                  {"recall_r1", interval_json(cs.recall_near)},
                                  {"binned_total", cs.binned_total},
                                  {"subgoals_total", cells_json(rep.bins, cs.subgoals_total)}});
  }
  doc["learning_curve"] = nlohmann::json::array();
  for (std::size_t e = 0; e < rep.returns.size(); ++e)
    doc["learning_curve"].push_back({{"episode", e + 1},
                                     {"return", interval_json(rep.returns[e])},
                                     {"success", interval_json(rep.success[e])},
                                     {"steps", interval_json(rep.episode_steps[e])}});
  doc["runs"] = nlohmann::json::array();
  for (const ContinuousRunResult& run : rep.runs) {
    nlohmann::json episodes = nlohmann::json::array();
    for (std::size_t e = 0; e < run.episodes.size(); ++e)
      episodes.push_back({{"steps", run.episodes[e].steps},
                          {"return", run.episodes[e].total_reward},
                          {"terminated", run.episodes[e].terminated},
                          {"truncated", run.episodes[e].truncated},
                          {"epsilon", run.epsilon[e]}});
    nlohmann::json cps = nlohmann::json::array();
    for (const CheckpointResult& cp : run.checkpoints) {
      nlohmann::json conc = nlohmann::json::array();
      for (const Concentration& x : cp.concentration)
        conc.push_back({{"radius", x.radius}, {"mass_share", x.mass_share}, {"visit_share", x.visit_share}});
      cps.push_back({{"episode", cp.episode},
                     {"events", cp.events},
                     {"subgoals", cells_json(rep.bins, cp.subgoals)},
                     {"threshold", cp.threshold ? nlohmann::json(*cp.threshold) : nlohmann::json(nullptr)},
                     {"r0", score_json(cp.exact)},
                     {"r1", score_json(cp.near)},
                     {"concentration", conc}});
    }
    doc["runs"].push_back({{"run", run.run},
                           {"seed", run.seed},
                           {"seconds", run.seconds},
                           {"steps", run.steps},
                           {"gradient_steps", run.gradient_steps},
                           {"choices", {{"main", run.choices[0]}, {"aggregation", run.choices[1]}}},
                           {"events", run.events.size()},
                           {"episodes", episodes},
                           {"checkpoints", cps}});
  }
  return doc;
}

std::vector<std::vector<std::string>> concentration_rows(const ContinuousReport& rep) {
  std::vector<std::vector<std::string>> rows = {
      {"episode", "radius",
       rep.config.detector.statistic == ContinuousStatistic::model_changes
           ? std::string("model-change share")
           : fmt::format("{} share", statistic_name(rep.config.detector.statistic)),
       "visit share", "area share", "mass / area", "mass / visits"}};
  for (const CheckpointSummary& cs : rep.checkpoints)
    for (std::size_t k = 0; k < rep.config.radii.size(); ++k)
      rows.push_back({std::to_string(cs.episode), fmt::format("{:g}", rep.config.radii[k]),
                      interval_text(cs.mass_share[k], 3), interval_text(cs.visit_share[k], 3), fixed(rep.area_share[k]),
                      fixed(cs.mass_share[k].mean / rep.area_share[k], 2),
                      fixed(cs.mass_share[k].mean / cs.visit_share[k].mean, 2)});
  return rows;
}

std::string events_csv(const ContinuousReport& rep) {
  std::string out = "run,episode,step,x,y,from,to\n";
  for (const ContinuousRunResult& run : rep.runs)
    for (const ModelChangeEvent& e : run.events)
      out += fmt::format("{},{},{},{:.6g},{:.6g},{},{}\n", run.run, e.episode + 1, e.step, e.position.x, e.position.y,
                         e.from == Space::main ? "main" : "aggregation", e.to == Space::main ? "main" : "aggregation");
  return out;
}

figures::Figure learning_curve(const ContinuousReport& rep) {
  figures::Series ret{"mean return (95% Student-t band)", {}, {}, {}, {}, 0};
  figures::Series ok{"goal reached (95% Wilson band)", {}, {}, {}, {}, 1};
  for (std::size_t e = 0; e < rep.returns.size(); ++e) {
    const double x = static_cast<double>(e + 1);
    ret.x.push_back(x);
    ret.y.push_back(rep.returns[e].mean);
    ret.lo.push_back(rep.returns[e].lo);
    ret.hi.push_back(rep.returns[e].hi);
    ok.x.push_back(x);
    ok.y.push_back(rep.success[e].mean);
    ok.lo.push_back(rep.success[e].lo);
    ok.hi.push_back(rep.success[e].hi);
  }
  figures::LinePlot a;
  a.title = fmt::format("return per episode ({} runs)", rep.runs.size());
  a.x_label = "episode";
  a.y_label = "return";
  a.series = {ret};
  figures::LinePlot b;
  b.title = "goal reached";
  b.x_label = "episode";
  b.y_label = "fraction of runs";
  b.series = {ok};
  figures::Grid grid;
  grid.title = "continuous rooms: learning curve";
  grid.panels = {{figures::line_plot_figure(a), figures::line_plot_figure(b)}};
  return figures::compose_grid(grid).front();
}

int run_continuous(ContinuousOptions& o, Streams& io, const CLI::App&) {
  ContinuousExperimentConfig& c = o.config;
  c.threads = o.output.threads;
  // Parse and validate everything before any work or output.
  try {
    figures::parse_formats(o.output.figure_format);
    c.dqn.hidden = parse_int_list("hidden", o.hidden, 1, 4096);
    c.dqn.optimizer.kind = parse_optimizer(o.optimizer);
    c.dqn.loss = parse_loss(o.loss);
    c.postprocess.nms = parse_nms_mode(o.nms);
    c.detector.statistic = parse_statistic(o.statistic);
    if (o.checkpoints.empty()) {
      c.checkpoints.clear();
      for (int e = 10; e <= c.episodes; e += 10) c.checkpoints.push_back(e);
      if (c.checkpoints.empty() || c.checkpoints.back() != c.episodes) c.checkpoints.push_back(std::max(1, c.episodes));
    } else {
      c.checkpoints = parse_int_list("checkpoints", o.checkpoints, 1, 100000);
    }
    c.radii = parse_real_list("radii", o.radii, 1e-9, 1e9);
    require_unique_reals("radii", c.radii);
    if (!o.geometry.empty()) {
      nlohmann::json doc;
      try {
        doc = nlohmann::json::parse(read_file(o.geometry));
      } catch (const nlohmann::json::exception& e) {
        throw ConfigError("geometry", fmt::format("{}: not valid JSON: {}", o.geometry, e.what()));
      } catch (const Error& e) {
        throw ConfigError("geometry", e.what());
      }
      c.geometry = geometry_from_json(doc);
    }
    c.validate();
  } catch (const ConfigError& e) {
    rethrow_as_flag(e);
  }
  CommandRun command_run({"continuous", &o.output, false, false, {}, [] { return std::string(); }}, io);
  const ContinuousReport rep = run_continuous_experiment(
      c, [&](long long done, long long total) { command_run.progress().update(done, total); });
  command_run.progress().finish();
  const nlohmann::json doc = report_json(rep);

  long long steps = 0;
  for (const ContinuousRunResult& run : rep.runs) steps += run.steps;

  int code = 0;
  if (OutputSet* output = command_run.output()) {
    const std::vector<figures::Format> formats = figures::parse_formats(o.output.figure_format);
    // Results first, figures after: a figure that cannot be drawn loses nothing else.
    output->write("continuous.json", doc.dump(1) + "\n");
    output->write("events.csv", events_csv(rep));
    output->write("manifest.json", make_manifest("continuous", io.argv, full_config_json(c)).dump(1) + "\n");
    figures::Grid grid;
    grid.panels.emplace_back();
    grid.max_columns = 4;
    for (const CheckpointSummary& cs : rep.checkpoints) {
      const std::string title = rep.runs.size() == 1
                                    ? fmt::format("model changes, episode {} (seed {})", cs.episode, c.seed)
                                    : fmt::format("model changes, episode {} ({} runs)", cs.episode, rep.runs.size());
      output->write_figure(
          fmt::format("model-changes-ep{}", cs.episode),
          [&] { return binned_map_figure(c.geometry, rep.bins, cs.binned_total, cs.subgoals_total, title); }, formats);
      grid.panels.back().push_back(binned_map_figure(c.geometry, rep.bins, cs.binned_total, cs.subgoals_total,
                                                     fmt::format("episode {}", cs.episode)));
    }
    grid.title = fmt::format("{}: model changes and detected regions (dots), slip {}", c.geometry.name, c.env.slip);
    std::vector<figures::Figure> pages;
    try {
      pages = figures::compose_grid(grid);
    } catch (const std::exception& e) {
      io.err << "warning: model-changes not drawn: " << e.what() << "\n";
      code = 1;
    }
    for (std::size_t page = 0; page < pages.size(); ++page)
      output->write_figure(
          page == 0 ? std::string("model-changes") : fmt::format("model-changes-page{}", page + 1),
          [&, page] { return pages[page]; }, formats);
    output->write_figure(
        "learning-curve", [&] { return learning_curve(rep); }, formats);
    code = command_run.commit(nullptr, code);
  }

  if (o.output.format == "json") {
    io.out << doc.dump(1) << "\n";
    return code;
  }
  if (o.output.format == "csv") {
    io.out << format_csv(concentration_rows(rep));
    return code;
  }
  io.out << fmt::format("{} (slip {}, {} episodes of at most {} steps, {} run{}, seed {})\n", c.geometry.name,
                        c.env.slip, c.episodes, c.max_steps, c.runs, c.runs == 1 ? "" : "s", c.seed);
  if (c.detector.statistic != ContinuousStatistic::model_changes)
    io.out << fmt::format(
        "\nstatistic: {} (mass = the statistic summed over evaluated states; binned map = its mean "
        "per bin)\n",
        statistic_name(c.detector.statistic));
  io.out
      << "\nmodel-change mass within a radius of the doorway vs the area that radius covers (mean [95% interval]):\n";
  io.out << format_table(concentration_rows(rep));
  io.out << "\nsubgoal regions (Otsu + NMS on the binned map), scored against the doorway bins:\n";
  std::vector<std::vector<std::string>> det = {{"episode", "events", "regions", "P@0", "R@0", "P@1", "R@1"}};
  for (const CheckpointSummary& cs : rep.checkpoints)
    det.push_back({std::to_string(cs.episode), interval_text(cs.events, 0), interval_text(cs.detected, 1),
                   interval_text(cs.precision_exact), interval_text(cs.recall_exact), interval_text(cs.precision_near),
                   interval_text(cs.recall_near)});
  io.out << format_table(det);
  io.out << "\nlearning curve (mean over runs and the block's episodes):\n";
  std::vector<std::vector<std::string>> lc = {{"episodes", "return", "goal reached", "steps"}};
  const int block = std::max(1, c.episodes / 5);
  for (int start = 0; start < c.episodes; start += block) {
    const int end = std::min(c.episodes, start + block);
    double ret = 0, ok = 0, st = 0;
    for (int e = start; e < end; ++e) {
      ret += rep.returns[static_cast<std::size_t>(e)].mean;
      ok += rep.success[static_cast<std::size_t>(e)].mean;
      st += rep.episode_steps[static_cast<std::size_t>(e)].mean;
    }
    const double n = end - start;
    lc.push_back({fmt::format("{}-{}", start + 1, end), fmt::format("{:.1f}", ret / n), fmt::format("{:.2f}", ok / n),
                  fmt::format("{:.1f}", st / n)});
  }
  io.out << format_table(lc);
  io.out << fmt::format("\n{} environment steps in {:.2f} s ({:.0f} steps/s including detection)\n", steps, rep.seconds,
                        rep.seconds > 0 ? static_cast<double>(steps) / rep.seconds : 0.0);
  if (!o.output.out.empty())
    io.out << fmt::format(
        "wrote {}/continuous.json, manifest.json, events.csv, model-changes*.png, learning-curve.png\n", o.output.out);
  return code;
}

}  // namespace

RoomsGeometry geometry_from_json(const nlohmann::json& doc) {
  if (!doc.is_object()) throw ConfigError("geometry", "the geometry must be a JSON object");
  static const std::vector<std::string> known = {"name",       "width", "height", "wall_segments",
                                                 "wall_rects", "goal",  "starts", "doorways"};
  for (const auto& [key, value] : doc.items())
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw ConfigError("geometry", fmt::format("unknown key '{}' (known: {})", key, fmt::join(known, ", ")));
  RoomsGeometry g;
  g.name = doc.value("name", std::string("custom-continuous-rooms"));
  const auto& w = required(doc, "width");
  const auto& h = required(doc, "height");
  if (!w.is_number() || !h.is_number()) throw ConfigError("geometry", "'width' and 'height' must be numbers");
  g.width = w.get<double>();
  g.height = h.get<double>();
  g.goal = rect_from(required(doc, "goal"), "goal");
  g.wall_segments.clear();
  for (const auto& s : list_at(doc, "wall_segments")) {
    const auto v = rect_values(s, "wall_segments");
    g.wall_segments.push_back(Segment{{v[0], v[1]}, {v[2], v[3]}});
  }
  g.wall_rects.clear();
  for (const auto& r : list_at(doc, "wall_rects")) g.wall_rects.push_back(rect_from(r, "wall_rects"));
  g.starts.clear();
  if (!required(doc, "starts").is_array()) throw ConfigError("geometry", "'starts' must be a list of [x, y]");
  for (const auto& p : doc.at("starts")) g.starts.push_back(point_from(p, "starts"));
  g.doorways.clear();
  for (const auto& r : list_at(doc, "doorways")) g.doorways.push_back(rect_from(r, "doorways"));
  return g;
}

nlohmann::json geometry_to_json(const RoomsGeometry& g) {
  nlohmann::json segs = nlohmann::json::array(), rects = nlohmann::json::array(), starts = nlohmann::json::array(),
                 doors = nlohmann::json::array();
  for (const Segment& s : g.wall_segments) segs.push_back({s.a.x, s.a.y, s.b.x, s.b.y});
  for (const Rect& r : g.wall_rects) rects.push_back({r.x0, r.y0, r.x1, r.y1});
  for (const Vec2 p : g.starts) starts.push_back({p.x, p.y});
  for (const Rect& r : g.doorways) doors.push_back({r.x0, r.y0, r.x1, r.y1});
  return {{"name", g.name},        {"width", g.width},    {"height", g.height},
          {"wall_segments", segs}, {"wall_rects", rects}, {"goal", {g.goal.x0, g.goal.y0, g.goal.x1, g.goal.y1}},
          {"starts", starts},      {"doorways", doors}};
}

Command make_continuous_command() {
  return listed_command<ContinuousOptions>(
      "continuous", "DQN + Monte-Carlo dropout on the continuous two rooms: model changes (Algorithm 2)",
      run_continuous);
}

}  // namespace subgoal::cli
