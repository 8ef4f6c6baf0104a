#include "cli/npy.hpp"

#include <bit>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace subgoal::cli {

namespace {

static_assert(std::endian::native == std::endian::little, "the .npy writer stores the host's little-endian bytes");

std::string header(const char* descr, const std::vector<std::size_t>& shape, std::size_t count) {
  std::size_t product = 1;
  std::string dims;
  for (std::size_t d : shape) {
    product *= d;
    dims += fmt::format("{}, ", d);
  }
  if (product != count) throw std::invalid_argument("npy: the shape does not match the number of values");
  // "(3,)" for one axis, "(2, 3)" for more.
  if (shape.size() == 1)
    dims.resize(dims.size() - 1);
  else if (shape.size() > 1)
    dims.resize(dims.size() - 2);
  std::string dict = fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': ({}), }}", descr, dims);
  // Magic (6) + version (2) + header length (2) + dict + padding + '\n' is a multiple of 64.
  const std::size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(dict.size() & 0xFF);
  out += static_cast<char>(dict.size() >> 8);
  return out + dict;
}

template <class T>
std::string encode(const char* descr, std::span<const T> values, const std::vector<std::size_t>& shape) {
  std::string out = header(descr, shape, values.size());
  const std::size_t offset = out.size();
  out.resize(offset + values.size_bytes());
  if (!values.empty()) std::memcpy(out.data() + offset, values.data(), values.size_bytes());
  return out;
}

}  // namespace

std::string npy_float64(std::span<const double> values, const std::vector<std::size_t>& shape) {
  return encode("<f8", values, shape);
}

std::string npy_int32(std::span<const std::int32_t> values, const std::vector<std::size_t>& shape) {
  return encode("<i4", values, shape);
}

}  // namespace subgoal::cli
