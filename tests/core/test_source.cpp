// source.hpp and experiment.hpp: the registry, the checked SubgoalSource front, reset() equals a
// fresh object, determinism, a conformance sweep over every registered source and built-in map,
// and run_detection's own checks.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core_test_helpers.hpp"
#include "subgoal/core_sources.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/source.hpp"

using namespace subgoal;
using subgoal::test::FakeLearner;
using subgoal::test::room;

namespace {

// A trivial source for registry tests: counts visits of s'.
class VisitSource final : public SubgoalSource {
 public:
  explicit VisitSource(const SourceContext& c)
      : SubgoalSource(c, {}), visits_(static_cast<std::size_t>(c.num_states()), 0.0) {}

 private:
  void do_observe(const Transition& t, const QTableView&) override {
    visits_[static_cast<std::size_t>(t.next_state)] += 1;
  }
  std::span<const double> do_scores() const override { return visits_; }
  void do_reset() override { std::fill(visits_.begin(), visits_.end(), 0.0); }
  std::vector<double> visits_;
};

SourceInfo visit_info(const std::string& name = "visits") {
  return {name, "visit counts (test)", [](const SourceContext& c, const ParamMap&) -> std::unique_ptr<SubgoalSource> {
            return std::make_unique<VisitSource>(c);
          }};
}

struct Trace {
  std::vector<StateId> starts;
  std::vector<std::vector<std::pair<Transition, std::vector<double>>>> steps;  // per episode: (t, Q table)
};

// Records a real run's experience so it can be replayed into other sources.
Trace record(const GridWorld& env, int episodes, std::uint64_t seed) {
  Trace trace;
  Sarsa learner(env.num_states(), env.num_actions());
  struct Rec {
    Trace* t;
    void on_episode_begin(StateId s, const Sarsa&) {
      t->starts.push_back(s);
      t->steps.emplace_back();
    }
    void on_step(const Transition& tr, const Sarsa& l) {
      const QTableView v = l.view();
      t->steps.back().emplace_back(tr, std::vector<double>(v.values, v.values + v.num_states * v.num_actions));
    }
    void on_episode_end(const EpisodeSummary&, const Sarsa&) {}
  } rec{&trace};
  Rng rng(seed);
  for (int e = 0; e < episodes; ++e) run_episode(env, learner, rng, default_episode_cap(env.map()), rec);
  return trace;
}

void replay(SubgoalSource& src, const Trace& trace, int num_actions, std::vector<SubgoalList>* history = nullptr) {
  for (std::size_t e = 0; e < trace.starts.size(); ++e) {
    QTableView start_view{nullptr, src.num_states(), num_actions, 0.3};
    std::vector<double> zeros(static_cast<std::size_t>(src.num_states() * num_actions), 0.0);
    start_view.values = e == 0 || trace.steps[e - 1].empty() ? zeros.data() : trace.steps[e - 1].back().second.data();
    src.begin_episode(trace.starts[e], start_view);
    for (const auto& [t, table] : trace.steps[e]) src.observe(t, {table.data(), src.num_states(), num_actions, 0.3});
    src.end_episode();
    if (history) history->push_back(src.subgoals());
  }
}

void check_same_state(const SubgoalSource& a, const SubgoalSource& b) {
  const auto sa = a.scores(), sb = b.scores();
  REQUIRE(sa.size() == sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) CHECK(sa[i] == sb[i]);
  CHECK(a.subgoals() == b.subgoals());
  CHECK(a.threshold() == b.threshold());
  const auto da = a.diagnostics(), db = b.diagnostics();
  REQUIRE(da.size() == db.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    CHECK(da[i].name == db[i].name);
    CHECK(da[i].values == db[i].values);
  }
}

}  // namespace

TEST_CASE("registry: unknown names throw ConfigError listing the known ones") {
  SourceRegistry reg;
  try {
    (void)reg.find("free-energy");
    FAIL("empty registry found a source");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == "source");
  }
  register_core_sources(reg);
  reg.add(visit_info());
  CHECK(reg.contains("free-energy"));
  CHECK(reg.contains("visits"));
  CHECK_FALSE(reg.contains("betweenness-typo"));
  try {
    (void)reg.create("betweenness-typo", SourceContext{room("two-rooms"), 4, 1});
    FAIL("created an unknown source");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == "source");
    const std::string what = e.what();
    CHECK(what.find("betweenness-typo") != std::string::npos);
    CHECK(what.find("free-energy") != std::string::npos);
    CHECK(what.find("visits") != std::string::npos);
  }
  REQUIRE(reg.entries().size() == 2);
  CHECK(reg.entries()[0].name == "free-energy");
  CHECK_FALSE(reg.entries()[0].summary.empty());
}

TEST_CASE("registry: duplicate registration throws and leaves the table unchanged") {
  SourceRegistry reg;
  register_core_sources(reg);
  CHECK_THROWS_AS(register_core_sources(reg), Error);
  CHECK_THROWS_AS(reg.add(visit_info("free-energy")), Error);
  CHECK(reg.entries().size() == 1);
  reg.add(visit_info());
  CHECK_THROWS_AS(reg.add(visit_info()), Error);
  CHECK(reg.entries().size() == 2);
}

TEST_CASE("registry: create passes the parameters to the factory and rejects bad ones") {
  SourceRegistry reg;
  register_core_sources(reg);
  const SourceContext ctx{room("two-rooms"), 4, 1};
  const auto src = reg.create("free-energy", ctx, {{"alpha", "2"}, {"nms-radius", "2"}});
  const auto* fe = dynamic_cast<const FreeEnergySource*>(src.get());
  REQUIRE(fe != nullptr);
  CHECK(fe->config().alpha == 2.0);
  CHECK(fe->postprocess().nms_radius == 2);
  CHECK(src->num_states() == 101);
  try {
    (void)reg.create("free-energy", ctx, {{"alpah", "2"}});
    FAIL("accepted an unknown parameter");
  } catch (const ConfigError& e) {
    CHECK(e.parameter().find("alpah") != std::string::npos);
  }
  CHECK_THROWS_AS((void)reg.create("free-energy", ctx, {{"beta", "-3"}}), ConfigError);
}

TEST_CASE("source front: bad ids throw std::out_of_range before reaching the source") {
  const auto m = room("two-rooms");
  FreeEnergySource src(SourceContext{m, 4, 1});
  FakeLearner fl(m->num_states(), 4);
  const int n = m->num_states();
  CHECK_THROWS_AS(src.begin_episode(-1, fl.view()), std::out_of_range);
  CHECK_THROWS_AS(src.begin_episode(n, fl.view()), std::out_of_range);
  src.begin_episode(0, fl.view());
  CHECK_THROWS_AS(src.observe({-1, 0, -1, 0, false, false}, fl.view()), std::out_of_range);
  CHECK_THROWS_AS(src.observe({n, 0, -1, 0, false, false}, fl.view()), std::out_of_range);
  CHECK_THROWS_AS(src.observe({0, 0, -1, n, false, false}, fl.view()), std::out_of_range);
  CHECK_THROWS_AS(src.observe({0, 0, -1, -1, false, false}, fl.view()), std::out_of_range);
  CHECK_THROWS_AS(src.observe({0, 4, -1, 1, false, false}, fl.view()), std::out_of_range);
  CHECK_THROWS_AS(src.observe({0, -1, -1, 1, false, false}, fl.view()), std::out_of_range);
  // Nothing was recorded by the rejected calls.
  for (ActionId a = 0; a < 4; ++a) CHECK(src.stats(0, a).n == 0);
  // A valid call works.
  CHECK_NOTHROW(src.observe({0, 3, -1, 1, false, false}, fl.view()));
  CHECK(src.stats(0, 3).n == 1);
  // Bad contexts.
  CHECK_THROWS_AS(FreeEnergySource(SourceContext{nullptr, 4, 1}), Error);
  CHECK_THROWS_AS(FreeEnergySource(SourceContext{m, 0, 1}), ConfigError);
  CHECK_THROWS_AS(FreeEnergySource(SourceContext{m, max_actions + 1, 1}), ConfigError);
  // Five actions (a transfer map) are fine and checked the same way.
  const auto t = room("transfer-rooms");
  FreeEnergySource five(SourceContext{t, 5, 1});
  FakeLearner f5(t->num_states(), 5);
  five.begin_episode(0, f5.view());
  CHECK_NOTHROW(five.observe({0, 4, -1, 0, false, false}, f5.view()));
  CHECK_THROWS_AS(five.observe({0, 5, -1, 0, false, false}, f5.view()), std::out_of_range);
}

TEST_CASE("source: reset() equals a fresh object, and the same transitions give bit-identical results") {
  const std::uint64_t seed = 21;
  CAPTURE(seed);
  const auto m = room("two-rooms");
  const GridWorld env(m);
  const Trace trace = record(env, 20, seed);
  SourceRegistry reg;
  register_core_sources(reg);
  reg.add(visit_info());
  for (const auto& info : reg.entries()) {
    CAPTURE(info.name);
    const SourceContext ctx{m, 4, seed};
    auto used = reg.create(info.name, ctx);
    replay(*used, trace, 4);
    CHECK_FALSE(used->subgoals().empty());  // it did learn something
    used->reset();
    auto fresh = reg.create(info.name, ctx);
    check_same_state(*used, *fresh);
    // Replaying the same experience into both gives identical scores and subgoal histories.
    std::vector<SubgoalList> h1, h2;
    replay(*used, trace, 4, &h1);
    replay(*fresh, trace, 4, &h2);
    check_same_state(*used, *fresh);
    CHECK(h1 == h2);
    if (auto* a = dynamic_cast<FreeEnergySource*>(used.get())) {
      auto* b = dynamic_cast<FreeEnergySource*>(fresh.get());
      for (StateId s = 0; s < m->num_states(); ++s) {
        CHECK(a->last_choice(s) == b->last_choice(s));
        for (ActionId act = 0; act < 4; ++act) CHECK(a->stats(s, act).s2 == b->stats(s, act).s2);
      }
    }
  }
}

TEST_CASE("source: conformance over every registered source and every built-in map") {
  const std::uint64_t seed = 3;
  CAPTURE(seed);
  SourceRegistry reg;
  register_core_sources(reg);
  for (const auto& room_info : benchmark_rooms()) {
    const auto m = room(std::string(room_info.name).c_str());
    const GridWorld env(m);
    for (const auto& info : reg.entries()) {
      CAPTURE(room_info.name);
      CAPTURE(info.name);
      auto src = reg.create(info.name, SourceContext{m, env.num_actions(), seed});
      CHECK(src->scores().size() == static_cast<std::size_t>(m->num_states()));
      Sarsa learner(env.num_states(), env.num_actions());
      DetectionRunConfig cfg;
      cfg.episodes = 5;
      cfg.max_steps = 150;
      Rng rng(seed);
      SubgoalSource* sources[] = {src.get()};
      const auto history = run_detection(env, learner, sources, cfg, rng);
      REQUIRE(history.size() == 5);
      const auto scores = src->scores();
      REQUIRE(scores.size() == static_cast<std::size_t>(m->num_states()));
      for (double v : scores) CHECK(std::isfinite(v));
      const SubgoalList& sg = src->subgoals();
      CHECK(std::is_sorted(sg.begin(), sg.end()));
      CHECK(std::adjacent_find(sg.begin(), sg.end()) == sg.end());
      for (StateId s : sg) {
        CHECK(s >= 0);
        CHECK(s < m->num_states());
        CHECK(scores[static_cast<std::size_t>(s)] > 0);
      }
      CHECK(history.back().sources[0].subgoals == sg);
      for (const auto& d : src->diagnostics()) CHECK(d.values.size() == static_cast<std::size_t>(m->num_states()));
    }
  }
}

TEST_CASE("run_detection: deterministic, records per-episode subgoals, checks its inputs") {
  const std::uint64_t seed = 13;
  CAPTURE(seed);
  const auto m = room("two-rooms");
  const GridWorld env(m);
  auto run = [&](std::vector<int>* progress) {
    Sarsa learner(env.num_states(), 4);
    FreeEnergySource src(SourceContext{m, 4, seed});
    SubgoalSource* sources[] = {&src};
    DetectionRunConfig cfg;
    cfg.episodes = 12;
    Rng rng(seed);
    DetectionHooks hooks;
    hooks.progress = [&](long long done, long long total) {
      if (progress) progress->push_back(static_cast<int>(done * 1000 + total));
    };
    auto h = run_detection(env, learner, sources, cfg, rng, hooks);
    return std::make_pair(h, src.model_changes());
  };
  std::vector<int> progress;
  const auto [h1, mc1] = run(&progress);
  const auto [h2, mc2] = run(nullptr);
  REQUIRE(h1.size() == 12);
  CHECK(mc1 == mc2);
  for (std::size_t e = 0; e < h1.size(); ++e) {
    CAPTURE(e);
    CHECK(h1[e].summary.steps == h2[e].summary.steps);
    CHECK(h1[e].summary.total_reward == h2[e].summary.total_reward);
    CHECK(h1[e].sources[0].subgoals == h2[e].sources[0].subgoals);
    CHECK(h1[e].sources[0].threshold == h2[e].sources[0].threshold);
    CHECK(h1[e].epsilon == 0.3);
    CHECK(h1[e].summary.steps <= 100);  // the map's cap
    CHECK(progress[e] == static_cast<int>(e + 1) * 1000 + 12);
  }
  // A different seed gives a different run.
  {
    Sarsa learner(env.num_states(), 4);
    FreeEnergySource src(SourceContext{m, 4, seed + 1});
    SubgoalSource* sources[] = {&src};
    DetectionRunConfig cfg;
    cfg.episodes = 12;
    Rng rng(seed + 1);
    (void)run_detection(env, learner, sources, cfg, rng);
    CHECK(src.model_changes() != mc1);
  }
  // Input checks.
  DetectionRunConfig bad;
  bad.episodes = 0;
  Sarsa learner(env.num_states(), 4);
  Rng rng(1);
  try {
    (void)run_detection(env, learner, {}, bad, rng);
    FAIL("accepted 0 episodes");
  } catch (const ConfigError& e) {
    CHECK(e.parameter() == "episodes");
  }
  DetectionRunConfig ok;
  ok.episodes = 1;
  Sarsa wrong(env.num_states() + 1, 4);
  CHECK_THROWS_AS((void)run_detection(env, wrong, {}, ok, rng), Error);
  FreeEnergySource other(SourceContext{room("four-rooms"), 4, 1});
  SubgoalSource* others[] = {&other};
  CHECK_THROWS_AS((void)run_detection(env, learner, others, ok, rng), Error);
  // max_steps overrides the cap; the paper-literal epsilon is recorded per episode.
  DetectionRunConfig short_cfg;
  short_cfg.episodes = 4;
  short_cfg.max_steps = 7;
  SarsaConfig sc;
  sc.schedule = Schedule::preset("paper-literal");
  Sarsa lit(env.num_states(), 4, sc);
  const auto hs = run_detection(env, lit, {}, short_cfg, rng);
  for (std::size_t e = 0; e < hs.size(); ++e) {
    CHECK(hs[e].summary.steps == 7);
    CHECK(hs[e].epsilon == sc.schedule.epsilon(static_cast<int>(e)));
    CHECK(hs[e].sources.empty());
  }
  CHECK(default_episode_cap(*m) == 100);
  CHECK(default_episode_cap(GridMap::parse("#####\n#S.G#\n#####\n", "nocap")) == 100);
  CHECK(default_episode_cap(load_benchmark_room("hallway")) == 150);
}
