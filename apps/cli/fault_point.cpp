#include "cli/fault_point.hpp"

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <string>
#include <string_view>

#include "subgoal/error.hpp"
#include "subgoal/parse_number.hpp"

namespace subgoal::cli {

namespace {

struct Fault {
  bool armed = false;
  FaultKind kind = FaultKind::unit;
  long long after = 0;
};

Fault read_fault() {
  const char* value = std::getenv("SUBGOAL_FAULT");
  if (value == nullptr || *value == '\0') return {};
  const std::string_view text(value);
  const auto colon = text.find(':');
  const std::string_view kind = text.substr(0, colon);
  const auto count =
      colon == std::string_view::npos ? std::nullopt : parse_whole_number<long long>(text.substr(colon + 1));
  if ((kind != "unit" && kind != "file") || !count || *count < 1)
    throw ConfigError("SUBGOAL_FAULT", "expected unit:N or file:N with N >= 1, got '" + std::string(text) + "'");
  return {true, kind == "unit" ? FaultKind::unit : FaultKind::file, *count};
}

Fault armed_fault;                   // written once by arm_fault_injection, before any thread starts
std::atomic<long long> event_count;  // events of the armed kind so far

}  // namespace

void arm_fault_injection() { armed_fault = read_fault(); }

void fault_point(FaultKind kind) {
  if (!armed_fault.armed || armed_fault.kind != kind) return;
  if (event_count.fetch_add(1, std::memory_order_relaxed) + 1 == armed_fault.after) std::raise(SIGKILL);
}

}  // namespace subgoal::cli
