#pragma once
/// \file options.hpp
/// Everything of subgoal::options: options and option sets, building options from subgoals,
/// option policies, the hierarchical learners and JSON export/import. The downstream comparison
/// (options from each source's subgoals, trained on tasks) is a runner of the study library:
/// subgoal/study/downstream.hpp.

#include "subgoal/options/build.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/options/option.hpp"
#include "subgoal/options/option_io.hpp"
#include "subgoal/options/option_policy.hpp"
