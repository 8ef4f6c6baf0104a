#include "subgoal/study/parallel.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "subgoal/error.hpp"

namespace subgoal::study {

void validate_threads(int threads) {
  if (threads < 0 || threads > max_threads)
    throw ConfigError("threads", fmt::format("{} is outside [0, {}] (0 = all cores)", threads, max_threads));
}

void ProgressReporter::add(long long units) {
  if (!progress_) return;
  const std::lock_guard lock(mutex_);
  done_ += units;
  progress_(done_, total_);
}

void for_each_run(std::size_t count, int threads, const std::function<void(std::size_t)>& body) {
  validate_threads(threads);
  const int workers = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
  if (workers == 1) {
    for (std::size_t i = 0; i < count; ++i) body(i);
    return;
  }
  tbb::task_arena arena(workers);
  // Grain 1: runs are coarse (a whole detection or training run each).
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1), [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) body(i);
    });
  });
}

}  // namespace subgoal::study
