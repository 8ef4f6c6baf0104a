#pragma once
/// \file options.hpp
/// Everything of subgoal::options: options and option sets, building options from subgoals,
/// option policies, the hierarchical learners, JSON export/import and the downstream comparison.

#include "subgoal/options/build.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/options/option.hpp"
#include "subgoal/options/option_io.hpp"
#include "subgoal/options/option_policy.hpp"
