#pragma once
/// \file npy.hpp
/// NumPy `.npy` files (format version 1.0, little-endian, C order): the sidecars that hold
/// per-state arrays so result JSON stays small (docs/result-format.md). `numpy.load` reads them.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace subgoal::cli {

/// The bytes of a float64 array of `shape` (the product of `shape` must equal `values.size()`).
std::string npy_float64(std::span<const double> values, const std::vector<std::size_t>& shape);
/// The bytes of an int32 array of `shape`.
std::string npy_int32(std::span<const std::int32_t> values, const std::vector<std::size_t>& shape);

}  // namespace subgoal::cli
