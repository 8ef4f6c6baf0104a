#pragma once
/// \file fault_point.hpp
/// Deterministic fault injection for the reliability tests (docs/cli-errors.md, "Fault
/// injection"): with `SUBGOAL_FAULT=KIND:N` in the environment, the process kills itself with
/// SIGKILL right after the N-th event of that kind, where a kill by another process would have to
/// guess the moment from the clock. Kinds: `unit` (a resume unit stored), `file` (a file of the
/// result set staged). Without the variable, a fault point costs one relaxed atomic load.

namespace subgoal::cli {

enum class FaultKind { unit, file };

/// Reads `SUBGOAL_FAULT` once, before any work (the CLI's entry point calls it): a malformed
/// value is a ConfigError naming the variable and the allowed forms.
void arm_fault_injection();

/// Counts one event of `kind`; raises SIGKILL when the armed fault names this kind and count.
void fault_point(FaultKind kind);

}  // namespace subgoal::cli
