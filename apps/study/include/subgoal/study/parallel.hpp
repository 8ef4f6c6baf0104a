#pragma once
/// \file parallel.hpp
/// The one way the study runners execute independent runs in parallel, with one thread-count rule
/// and one progress reporter. Every run writes only its own result slot, so results never depend
/// on the thread count or the schedule.

#include <cstddef>
#include <functional>
#include <mutex>

namespace subgoal::study {

/// The largest accepted thread count.
inline constexpr int max_threads = 1024;

/// Checks a user's thread count: an integer in [0, 1024], 0 meaning all cores. Throws
/// ConfigError("threads", ...) otherwise.
void validate_threads(int threads);

/// Progress in work units (episodes) done of the total, called from worker threads one call at a
/// time (the reporter serialises them). May be empty.
using Progress = std::function<void(long long done, long long total)>;

/// Counts finished work units across worker threads and forwards the running total.
class ProgressReporter {
 public:
  ProgressReporter(long long total, Progress progress) : total_(total), progress_(std::move(progress)) {}
  /// Adds `units` finished units; thread-safe.
  void add(long long units);
  long long total() const noexcept { return total_; }

 private:
  long long total_ = 0;
  long long done_ = 0;
  Progress progress_;
  std::mutex mutex_;
};

/// Calls `body(i)` once for every i in [0, count) on `threads` worker threads (0 = all cores,
/// 1 = in the calling thread, in order). `threads` must satisfy `validate_threads`.
void for_each_run(std::size_t count, int threads, const std::function<void(std::size_t)>& body);

}  // namespace subgoal::study
