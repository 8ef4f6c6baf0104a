#include "subgoal/baselines/reference_sources.hpp"

#include <algorithm>
#include <numeric>

#include "subgoal/error.hpp"
#include "subgoal/random.hpp"

namespace subgoal::baselines {

void OracleConfig::validate() const { check_params(*this); }

OracleConfig OracleConfig::from_params(const ParamMap& params) { return read_params(OracleConfig{}, params, "oracle"); }

OracleSource::OracleSource(const SourceContext& context, OracleConfig config)
    : SubgoalSource(context, config.postprocess), scores_(static_cast<std::size_t>(context.num_states()), 0.0) {
  config.validate();
  const auto& groups = has_map() || context.truth_groups.empty()
                           ? map("the ground truth (its bottleneck groups)").bottleneck_groups()
                           : context.truth_groups;
  for (const auto& group : groups) {
    for (StateId s : group) scores_[static_cast<std::size_t>(s)] = 1.0;
  }
}

void RandomConfig::validate() const { check_params(*this); }

RandomConfig RandomConfig::from_params(const ParamMap& params) { return read_params(RandomConfig{}, params, "random"); }

RandomSource::RandomSource(const SourceContext& context, RandomConfig config)
    : SubgoalSource(context, config.postprocess),
      config_(config),
      scores_(static_cast<std::size_t>(context.num_states()), 0.0) {
  config_.validate();
  draw(0);
}

void RandomSource::draw(std::uint64_t index) {
  Rng rng(derive_seed(context().seed, index));
  const int n = num_states();
  std::fill(scores_.begin(), scores_.end(), 0.0);
  cells_.clear();
  if (config_.detect == DetectRule::postprocess) {
    for (double& s : scores_) s = rng.uniform();
    return;
  }
  std::vector<StateId> pool(static_cast<std::size_t>(n));
  std::iota(pool.begin(), pool.end(), 0);
  const int k = std::min(config_.count, n);
  for (int i = 0; i < k; ++i) {
    const int j = i + rng.below(n - i);
    std::swap(pool[static_cast<std::size_t>(i)], pool[static_cast<std::size_t>(j)]);
  }
  cells_.assign(pool.begin(), pool.begin() + k);
  std::sort(cells_.begin(), cells_.end());
  for (StateId s : cells_) scores_[static_cast<std::size_t>(s)] = 1.0;
}

void RandomSource::do_end_episode() {
  ++episodes_;
  if (config_.redraw) draw(episodes_);
}

Detection RandomSource::do_detect() const {
  if (config_.detect == DetectRule::postprocess) return default_detection(scores());
  Detection d;
  d.subgoals = cells_;
  return d;
}

void RandomSource::do_reset() {
  episodes_ = 0;
  draw(0);
}

}  // namespace subgoal::baselines
