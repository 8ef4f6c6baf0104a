// `subgoal continuous`, in-process: outputs, manifest, JSON, and configuration errors (exit 2,
// nothing written).
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cmd_continuous.hpp"
#include "cli/command.hpp"
#include "cli/figures.hpp"
#include "cli_test_helpers.hpp"
#include "subgoal/error.hpp"
#include "subgoal/figures/heatmap.hpp"

namespace fs = std::filesystem;

using subgoal::testing::fresh_dir;
using Result = subgoal::testing::CliResult;

namespace {
const auto& run_cli = subgoal::testing::run_cli;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A small, fast configuration.
std::vector<std::string> small(const fs::path& out) {
  return {"continuous", "--episodes",        "3",     "--runs",           "2",     "--seed",       "5", "--max-steps",
          "40",         "--hidden",          "16,16", "--dropout-passes", "6",     "--neighbours", "4", "--checkpoints",
          "2,3",        "--learning-starts", "20",    "--no-progress",    "--out", out.string()};
}

}  // namespace

TEST_CASE("continuous: writes JSON, manifest, events and figures - the table names the measures") {
  const fs::path dir = fresh_dir("continuous-ok");
  const Result r = run_cli(small(dir));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("model-change share") != std::string::npos);
  CHECK(r.out.find("area share") != std::string::npos);
  CHECK(r.out.find("steps/s") != std::string::npos);
  for (const char* f : {"continuous.json", "manifest.json", "events.csv", "model-changes.png", "model-changes-ep2.png",
                        "model-changes-ep3.png", "learning-curve.png"})
    CHECK_MESSAGE(fs::exists(dir / f), f);
  const auto doc = nlohmann::json::parse(slurp(dir / "continuous.json"));
  CHECK(doc["command"] == "continuous");
  CHECK(doc["runs"].size() == 2);
  CHECK(doc["runs"][1]["seed"] == 6);
  CHECK(doc["checkpoints"].size() == 2);
  CHECK(doc["checkpoints"][1]["episode"] == 3);
  CHECK(doc["learning_curve"].size() == 3);
  CHECK(doc["config"]["dqn"]["hidden"] == nlohmann::json::array({16, 16}));
  CHECK(doc["config"]["geometry"]["name"] == "continuous-two-rooms-v1");
  const auto manifest = nlohmann::json::parse(slurp(dir / "manifest.json"));
  CHECK(manifest["command"] == "continuous");
  CHECK(manifest["config"]["seed"] == 5);
  CHECK(manifest["argv"].size() == small(dir).size());
  // events.csv has one line per event plus the header.
  std::size_t events = 0;
  for (const auto& run : doc["runs"]) events += run["events"].get<std::size_t>();
  const std::string csv = slurp(dir / "events.csv");
  CHECK(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')) == events + 1);
  fs::remove_all(dir);
}

TEST_CASE("continuous: --format json prints the report - same seed, same numbers") {
  std::vector<std::string> args = small(fresh_dir("continuous-json"));
  args.pop_back();
  args.pop_back();  // no --out
  args.insert(args.end(), {"--format", "json"});
  const Result a = run_cli(args);
  REQUIRE(a.code == 0);
  args.insert(args.end(), {"--threads", "1"});
  const Result b = run_cli(args);
  REQUIRE(b.code == 0);
  auto ja = nlohmann::json::parse(a.out);
  auto jb = nlohmann::json::parse(b.out);
  CHECK(ja["runs"][0]["episodes"] == jb["runs"][0]["episodes"]);
  CHECK(ja["checkpoints"][1]["binned_total"] == jb["checkpoints"][1]["binned_total"]);
}

TEST_CASE("continuous: a user geometry file is read and bad geometry is a configuration error") {
  const fs::path dir = fresh_dir("continuous-geometry");
  fs::create_directories(dir);
  const fs::path good = dir / "good.json";
  std::ofstream(good) << R"({"name": "thin-wall", "width": 1, "height": 0.6,
    "wall_rects": [[0.48, 0.0, 0.52, 0.3]], "goal": [0.8, 0.0, 1.0, 0.2],
    "starts": [[0.05, 0.05]], "doorways": [[0.4, 0.3, 0.6, 0.6]]})";
  std::vector<std::string> args = small(dir / "out");
  args.insert(args.end(), {"--geometry", good.string(), "--format", "json"});
  const Result r = run_cli(args);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(nlohmann::json::parse(r.out)["config"]["geometry"]["name"] == "thin-wall");

  const fs::path bad = dir / "bad.json";
  std::ofstream(bad) << R"({"width": 1, "height": 1, "wall_rects": [[0.0, 0.0, 0.2, 0.2]],
    "goal": [0.8, 0.0, 1.0, 0.2], "starts": [[0.05, 0.05]]})";
  args = small(dir / "out-bad");
  args.insert(args.end(), {"--geometry", bad.string()});
  const Result e = run_cli(args);
  CHECK(e.code == 2);
  CHECK(e.err.find("geometry.starts") != std::string::npos);
  CHECK(e.err.find("inside the wall rectangle") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out-bad"));
  fs::remove_all(dir);
}

TEST_CASE("continuous: bad arguments exit 2, name the parameter and the range, and write nothing") {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--slip", "1.5"}, "slip"},
      {{"--episodes", "0"}, "episodes"},
      {{"--dropout", "0.95"}, "dropout"},
      {{"--learning-rate", "0"}, "learning-rate"},
      {{"--optimizer", "rmsprop"}, "optimizer"},
      {{"--checkpoints", "2,9"}, "checkpoints"},
      {{"--hidden", "16,0"}, "hidden"},
      {{"--dropout-passes", "0"}, "dropout-passes"},
      {{"--format", "xml"}, "format"},
      {{"--radii", "0.1,-1"}, "radii"},
      {{"--statistic", "entropy"}, "statistic"},
      {{"--min-visits", "0"}, "min-visits"},
  };
  for (const auto& [extra, parameter] : cases) {
    const fs::path dir = fresh_dir("continuous-bad-" + parameter);
    std::vector<std::string> args = small(dir);
    // Replace the option's value when small() already sets it (CLI11 rejects repeated options).
    const auto it = std::find(args.begin(), args.end(), extra[0]);
    if (it != args.end()) {
      *(it + 1) = extra[1];
    } else {
      args.insert(args.end(), extra.begin(), extra.end());
    }
    const Result r = run_cli(args);
    const std::string& name = parameter;  // doctest's INFO captures by reference: no structured binding
    INFO(name << ": " << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(parameter + ":") != std::string::npos);
    // The allowed range, or the allowed names of a choice.
    CHECK((r.err.find_first_of("[(") != std::string::npos || r.err.find("choose one of: ") != std::string::npos));
    CHECK_FALSE(fs::exists(dir));
  }
}

TEST_CASE("geometry JSON round-trips and rejects unknown keys") {
  const auto g = subgoal::continuous::RoomsGeometry::two_rooms();
  const auto back = subgoal::cli::geometry_from_json(subgoal::cli::geometry_to_json(g));
  CHECK(back.wall_segments == g.wall_segments);
  CHECK(back.goal == g.goal);
  CHECK(back.starts == g.starts);
  CHECK(back.doorways == g.doorways);
  auto doc = subgoal::cli::geometry_to_json(g);
  doc["wals"] = nlohmann::json::array();
  CHECK_THROWS_AS(subgoal::cli::geometry_from_json(doc), subgoal::ConfigError);
}

TEST_CASE("the binned-map figure shades bins by value / max with the colour bar's ramp, walls in black") {
  namespace fig = subgoal::figures;
  const subgoal::continuous::RoomsGeometry g = subgoal::continuous::RoomsGeometry::two_rooms();
  const subgoal::continuous::BinGrid b = subgoal::continuous::BinGrid::over(g, 0.1);
  std::vector<double> v(static_cast<std::size_t>(b.size()), 0.0);
  v[static_cast<std::size_t>(b.index(subgoal::Cell{0, 1}))] = 4.0;
  v[static_cast<std::size_t>(b.index(subgoal::Cell{0, 2}))] = 2.0;
  const fig::Figure f = subgoal::cli::binned_map_figure(g, b, v, {}, "test");
  const double scale = 2.0;  // pixels per point
  const fig::Raster img = fig::rasterize(f, scale);
  // Recover the layout from the figure kind (the CLI's spec: arena size, default scale).
  fig::ArenaMap spec;
  spec.width = g.width;
  spec.height = g.height;
  spec.title = "test";
  spec.value_label = "model changes";
  spec.goal = fig::Box{};
  spec.doorways.resize(g.doorways.size());
  const fig::ArenaLayout L = fig::arena_layout(spec);
  const auto pixel = [&](double x, double y) {  // arena point -> raster pixel
    return img.at(static_cast<int>((L.arena_x + x * L.scale) * scale),
                  static_cast<int>((L.arena_y + (g.height - y) * L.scale) * scale));
  };
  const subgoal::continuous::Rect r01 = b.rect(subgoal::Cell{0, 1}), r02 = b.rect(subgoal::Cell{0, 2});
  CHECK(pixel(r01.center().x, r01.center().y) == fig::arena_color(1.0));
  CHECK(pixel(r02.center().x, r02.center().y) == fig::arena_color(0.5));
  CHECK(fig::arena_color(0.0) == fig::white);
  // The colour bar repeats the ramp: its right end is the maximum's colour, its left end white.
  const fig::Rgb bar_right =
      img.at(static_cast<int>((L.bar_x + L.bar_w - 1) * scale), static_cast<int>((L.bar_y + L.bar_h / 2) * scale));
  const fig::Rgb bar_left =
      img.at(static_cast<int>((L.bar_x + 1) * scale), static_cast<int>((L.bar_y + L.bar_h / 2) * scale));
  CHECK(std::abs(bar_right.r - fig::arena_color(1.0).r) <= 3);
  CHECK(std::abs(bar_right.g - fig::arena_color(1.0).g) <= 3);
  CHECK(bar_left.g >= 250);
  CHECK(pixel(0.5, 0.8) == fig::black);   // the wall segment at x = 0.5
  CHECK(pixel(0.35, 0.8) == fig::white);  // an empty bin
}

TEST_CASE("continuous --statistic: the variants' settings are recorded - the default config has none of them") {
  std::vector<std::string> args = small(fresh_dir("continuous-statistic"));
  args.pop_back();
  args.pop_back();  // no --out
  args.insert(args.end(), {"--format", "json"});
  const Result plain = run_cli(args);
  REQUIRE(plain.code == 0);
  const auto jp = nlohmann::json::parse(plain.out);
  CHECK_FALSE(jp["config"]["detector"].contains("statistic"));
  CHECK_FALSE(jp["config"].contains("min_visits"));
  args.insert(args.end(), {"--statistic", "aliasing", "--exclude-goal", "false", "--min-visits", "2"});
  const Result r = run_cli(args);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["config"]["detector"]["statistic"] == "aliasing");
  CHECK(j["config"]["exclude_goal"] == false);
  CHECK(j["config"]["min_visits"] == 2);
  // The agent's experience does not depend on the statistic.
  CHECK(j["runs"][0]["episodes"] == jp["runs"][0]["episodes"]);
}
