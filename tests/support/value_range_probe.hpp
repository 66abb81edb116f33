// Values just outside and just inside a ValueRange (firmware/common/value_range.hpp), for the
// tests that every entry of a range table is enforced by each of its users (validate(), the OCP
// setters, the board file). "Just" is one step of the type T the value is kept in (one ulp of
// float or double; 1 for an integer range), so a bound moved or a comparison loosened by any
// amount shows.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "firmware/common/value_range.hpp"

namespace pampc {
namespace test {

template <typename T>
struct RangeProbe {
  std::vector<T> outside;  // each must be refused
  std::vector<T> inside;   // each must pass this range
};

// One step from b towards `to`: the next T, or from 0 the smallest normal T (a subnormal is no
// value anyone writes, and strtod reports it as out of range).
template <typename T>
T step(T b, T to) {
  if (b == T(0)) return to > T(0) ? std::numeric_limits<T>::min() : -std::numeric_limits<T>::min();
  return std::nextafter(b, to);
}

template <typename T>
RangeProbe<T> probe(const ValueRange& r) {
  RangeProbe<T> p;
  const T inf = std::numeric_limits<T>::infinity();
  const T lo = static_cast<T>(r.lo), hi = static_cast<T>(r.hi);
  if (std::isfinite(r.lo)) {
    if (r.integer) {
      p.outside.push_back(lo - T(1));
      p.inside.push_back(lo);
    } else if (r.lo_open) {
      p.outside.push_back(lo);
      p.inside.push_back(step(lo, inf));
    } else {
      p.outside.push_back(step(lo, -inf));
      p.inside.push_back(lo);
    }
  }
  if (std::isfinite(r.hi)) {
    if (r.integer) {
      p.outside.push_back(hi + T(1));
      p.inside.push_back(hi);
    } else if (r.hi_open) {
      p.outside.push_back(hi);
      p.inside.push_back(step(hi, -inf));
    } else {
      p.outside.push_back(step(hi, inf));
      p.inside.push_back(hi);
    }
  }
  if (r.integer) p.outside.push_back(lo + T(0.5));  // inside the interval, not whole
  return p;
}

}  // namespace test
}  // namespace pampc
