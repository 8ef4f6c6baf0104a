// The CLI's figures, console tables, intervals and HTML reports: what issue 13 asks of them.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/figures.hpp"
#include "cli/report.hpp"
#include "cli_test_helpers.hpp"
#include "subgoal/figures/grid.hpp"
#include "subgoal/io.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using subgoal::testing::fresh_dir;
using subgoal::testing::run_cli;

namespace {

/// Walks a results document and checks every {mean, lo, hi, n} object: lo <= mean <= hi and the
/// metric's range; returns the number of intervals checked.
int check_intervals(const json& node, const std::string& key, double lo_bound, double hi_bound) {
  int checked = 0;
  if (node.is_object()) {
    if (node.contains("mean") && node.contains("lo") && node.contains("hi") && node.contains("n")) {
      if (node["lo"].is_number() && node["hi"].is_number() && node["mean"].is_number()) {
        CAPTURE(key);
        CAPTURE(node.dump());
        const double m = node["mean"], lo = node["lo"], hi = node["hi"];
        CHECK(lo <= m);
        CHECK(m <= hi);
        CHECK(lo >= lo_bound);
        CHECK(hi <= hi_bound);
        ++checked;
      }
      return checked;
    }
    for (const auto& [k, v] : node.items()) {
      double a = lo_bound, b = hi_bound;
      const bool unit = k.rfind("precision", 0) == 0 || k.rfind("recall", 0) == 0 || k.rfind("f1", 0) == 0 ||
                        k.rfind("path_recall", 0) == 0 || k == "change_rate" || k == "doorway_hit_r1";
      if (unit) a = 0, b = 1;
      if (k == "detected") a = 0;
      if (k == "latency_r1" || k == "area_under_curve" || k == "final_steps" || k == "episodes_to_near_optimal") a = 1;
      checked += check_intervals(v, k, a, b);
    }
  } else if (node.is_array()) {
    for (const auto& v : node) checked += check_intervals(v, key, lo_bound, hi_bound);
  }
  return checked;
}

}  // namespace

TEST_CASE(
    "compare: the default console is a leaderboard within 100 columns and 40 lines - --table full has every row") {
  const fs::path dir = fresh_dir("leaderboard");
  const auto r = run_cli({"compare", "--runs", "2", "--episodes", "3", "--no-progress", "--out", dir.string()});
  REQUIRE(r.code == 0);
  std::istringstream lines(r.out);
  std::string line;
  int count = 0;
  std::size_t widest = 0;
  while (std::getline(lines, line)) ++count, widest = std::max(widest, line.size());
  CHECK(count <= 40);
  CHECK(widest <= 100);
  CHECK(r.out.find("oracle (ceiling)") != std::string::npos);
  CHECK(r.out.find("random (chance)") != std::string::npos);
  CHECK(r.out.find("best source per room") != std::string::npos);
  CHECK(r.out.find("Student-t") != std::string::npos);
  CHECK(r.out.find("Wilson") != std::string::npos);
  // results.csv has every (room, slip, source, metric) row and says which interval applies.
  const std::string csv = subgoal::read_file((dir / "results.csv").string());
  CHECK(csv.substr(0, csv.find('\n')) == "env,slip,source,episode,metric,mean,lo,hi,n,interval");
  const json doc = json::parse(subgoal::read_file((dir / "results.json").string()));
  const auto n_sources = static_cast<long>(doc["config"]["sources"].size());
  CHECK(n_sources >= 10);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 1 + 7 * 4 * n_sources * 12);
  CHECK(csv.find(",doorway_hit_r1,") != std::string::npos);
  CHECK(csv.find("wilson95") != std::string::npos);
  CHECK(doc["intervals"]["proportions"] == "Wilson score interval");
  CHECK(check_intervals(doc["metrics"], "", -INFINITY, INFINITY) > 1000);
  // Every source has a row in the report's leaderboard.
  const std::string html = subgoal::read_file((dir / "report.html").string());
  for (const auto& m : doc["config"]["sources"])
    CHECK(html.find("data-key=\"" + m.get<std::string>() + "\"") != std::string::npos);
  CHECK(html.find("src=\"http") == std::string::npos);
  CHECK(std::count(html.begin(), html.end(), '\n') > 100);
  fs::remove_all(dir);

  const auto full = run_cli({"compare", "--envs", "two-rooms", "--sources", "free-energy,oracle,random", "--slips",
                             "0,0.5", "--runs", "2", "--episodes", "3", "--no-progress", "--table", "full", "--metrics",
                             "f1_r1,doorway_hit_r1", "--sort", "doorway_hit_r1"});
  REQUIRE(full.code == 0);
  CHECK(full.out.find("hit@1") != std::string::npos);
  CHECK(full.out.find("P@1") == std::string::npos);
  CHECK(std::count(full.out.begin(), full.out.end(), '\n') == 2 + 2 + 2 * 3);
}

TEST_CASE("compare and train: bad --table, --metrics, --sort and --figure-format fail with exit 2 before any work") {
  const fs::path dir = fresh_dir("badfigure");
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--table", "wide"},
                                                {"--metrics", "f1_r1,bogus"},
                                                {"--sort", "speed"},
                                                {"--figure-format", "png,gif"}}) {
    std::vector<std::string> args = {"compare",    "--envs", "two-rooms", "--runs",    "1",
                                     "--episodes", "2",      "--out",     dir.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_cli(args);
    CAPTURE(extra[0]);
    CHECK(r.code == 2);
    CHECK(r.err.find(extra[0].substr(2)) != std::string::npos);
    CHECK_FALSE(fs::exists(dir));
  }
  const auto t = run_cli({"train", "--envs", "two-rooms", "--figure-format", "svg,tiff", "--out", dir.string()});
  CHECK(t.code == 2);
  CHECK_FALSE(fs::exists(dir));
}

TEST_CASE(
    "train: intervals stay in their ranges - --figure-format pdf adds PDFs - the report has every configuration") {
  const fs::path dir = fresh_dir("train-figures");
  const auto r = run_cli({"train", "--envs", "two-rooms", "--sources", "free-energy,random", "--runs", "3",
                          "--episodes", "12", "--detection-episodes", "5", "--learner", "intra-option-q",
                          "--no-progress", "--figure-format", "png,svg,pdf", "--out", dir.string()});
  REQUIRE(r.code == 0);
  for (const char* f : {"curves-two-rooms-v1.png", "curves-two-rooms-v1.svg", "curves-two-rooms-v1.pdf", "report.html"})
    CHECK(fs::exists(dir / f));
  CHECK(subgoal::read_file((dir / "curves-two-rooms-v1.pdf").string()).substr(0, 5) == "%PDF-");
  const json doc = json::parse(subgoal::read_file((dir / "results.json").string()));
  // Curves: steps per episode >= 1; counted over every curve point and summary.
  int checked = 0;
  for (const auto& env : doc["envs"])
    for (const auto& res : env["results"]) {
      checked += check_intervals(res["area_under_curve"], "area_under_curve", 1, INFINITY);
      checked += check_intervals(res["final_steps"], "final_steps", 1, INFINITY);
      for (std::size_t e = 0; e < res["curve"]["mean"].size(); ++e) {
        const double m = res["curve"]["mean"][e], lo = res["curve"]["lo"][e], hi = res["curve"]["hi"][e];
        CHECK(lo >= 1.0);
        CHECK(lo <= m);
        CHECK(m <= hi);
        ++checked;
      }
    }
  CHECK(checked > 20);
  const std::string html = subgoal::read_file((dir / "report.html").string());
  for (const char* c : {"primitives", "free-energy", "random", "ground-truth"})
    CHECK(html.find(std::string("data-key=\"") + c + "\"") != std::string::npos);
  CHECK(html.find("<svg") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("train's figure with 100 tasks is laid out on rows and pages instead of failing") {
  subgoal::options::DownstreamResult r;
  r.map_name = "big";
  r.configurations = {"primitives", "free-energy", "ground-truth"};
  for (int t = 0; t < 100; ++t) {
    r.tasks.push_back({"transfer-" + std::to_string(t), subgoal::Cell{1, t}, true, 10.0 + t});
    for (std::size_t c = 0; c < r.configurations.size(); ++c) {
      subgoal::options::ConfigurationResult cr;
      cr.task = static_cast<std::size_t>(t);
      cr.options_from = r.configurations[c];
      cr.learner = subgoal::options::LearnerKind::intra_option_q_learning;
      for (int e = 0; e < 20; ++e) cr.curve.push_back({100.0 / (e + 1) + 10, 10.0, 200.0, 3});
      r.results.push_back(std::move(cr));
    }
  }
  const subgoal::options::LearnerKind learners[] = {subgoal::options::LearnerKind::intra_option_q_learning};
  const std::vector<subgoal::figures::Figure> pages = subgoal::cli::learning_curve_grid(r, learners, 3);
  CHECK(pages.size() >= 2);
  for (const auto& page : pages) {
    CHECK(page.height <= 5000.0);
    CHECK(page.width <= 1400.0);
  }
  const fs::path dir = fresh_dir("hundred");
  fs::create_directories(dir);
  const subgoal::figures::Format png[] = {subgoal::figures::Format::png};
  const auto written = subgoal::cli::write_pages(pages, dir.string(), "curves-big", png);
  CHECK(written.size() == pages.size());
  CHECK(written[1] == "curves-big-page2.png");
  for (const auto& f : written) CHECK(fs::file_size(dir / f) > 1000);
  fs::remove_all(dir);
}
