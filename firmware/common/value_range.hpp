// The range a single parameter value must lie in, by the parameter's name: the one source of
// the single-value checks that validate(), the OCP setters and the board's parameter file all
// apply. Relations between values (min_thrust < max_thrust, horizon_s / dt_s whole nodes, ...)
// are not ranges; their owners check them explicitly.
//
//   inline constexpr ValueRange kRanges[] = {
//       PAMPC_RANGE_CLOSED("dt_s", 0.005, 1),        // dt_s must lie in [0.005, 1]
//       PAMPC_RANGE_ABOVE("fx", 0),                  // fx must be > 0
//       PAMPC_RANGE_FLAG("heading_to_poi"),          // heading_to_poi must be 0 or 1
//   };
//   if (!contains(kRanges[0], p.dt_s)) { *why = kRanges[0].message; ... }
//
// The macros write the numbers and the text of the message from the same tokens, so the two
// cannot drift apart; the strings are literals (static, nothing allocates). A bound given by
// another macro (PAMPC_MAX_COST_WEIGHT) is expanded before it is written into the text.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

namespace pampc {

struct ValueRange {
  const char* key;      // the parameter's name (detail::scalarSlot's, the board file's, --set's)
  double lo, hi;        // bounds; +-infinity: none on that side
  bool lo_open, hi_open;  // true: the bound itself is outside
  bool integer;         // only whole numbers
  const char* must;     // the range in words: "must lie in [0, 1e8]", "must be > 0", ...
  const char* message;  // key + " " + must: a refusal's static reason
};

// True when v lies in r (never for NaN). The comparison is in T, the type the value is kept
// in: a float parameter is compared against the float nearest to the bound, as it is stored.
template <typename T>
bool contains(const ValueRange& r, T v) {
  const T lo = static_cast<T>(r.lo);
  const T hi = static_cast<T>(r.hi);
  const bool low_ok = r.lo_open ? (v > lo) : (v >= lo);
  const bool high_ok = r.hi_open ? (v < hi) : (v <= hi);
  if (!(low_ok && high_ok)) return false;
  return !r.integer || v == std::floor(v);
}

// The entry of `key` in a table, nullptr when it has none.
template <std::size_t N>
const ValueRange* findRange(const ValueRange (&table)[N], const char* key) {
  if (key == nullptr) return nullptr;
  for (const ValueRange& r : table)
    if (std::strcmp(r.key, key) == 0) return &r;
  return nullptr;
}

// The first entry of `table` whose value lies outside its range, nullptr when all are inside.
// value(key, &v) reads the value of a key into v (a T) and returns false for a key it does not
// know: such an entry counts as outside, so a misspelt table key refuses every set (the tests
// pin that each key is a known parameter name).
template <typename T, std::size_t N, typename ValueOf>
const ValueRange* firstOutside(const ValueRange (&table)[N], ValueOf value) {
  for (const ValueRange& r : table) {
    T v{};
    if (!value(r.key, &v) || !contains(r, v)) return &r;
  }
  return nullptr;
}

namespace detail {
constexpr double kNoBound = std::numeric_limits<double>::infinity();

// The reader firstOutside() wants, over a slot function S* Slot(Params&, const char* name)
// (nullptr: no such name) of a parameter struct.
template <typename S, typename Params, S* (*Slot)(Params&, const char*)>
struct SlotReader {
  const Params& params;
  bool operator()(const char* key, S* v) const {
    const S* slot = Slot(const_cast<Params&>(params), key);  // read only
    if (slot == nullptr) return false;
    *v = *slot;
    return true;
  }
};
}  // namespace detail

}  // namespace pampc

// The range kinds in use. Each forwards to a _ form so that a macro given as a bound is expanded
// before # writes it into the text.
#define PAMPC_RANGE_TEXT_(x) #x
#define PAMPC_RANGE_CLOSED_(key, lo, hi) \
  ::pampc::ValueRange { key, lo, hi, false, false, false, \
    "must lie in [" PAMPC_RANGE_TEXT_(lo) ", " PAMPC_RANGE_TEXT_(hi) "]", \
    key " must lie in [" PAMPC_RANGE_TEXT_(lo) ", " PAMPC_RANGE_TEXT_(hi) "]" }
#define PAMPC_RANGE_LEFT_OPEN_(key, lo, hi) \
  ::pampc::ValueRange { key, lo, hi, true, false, false, \
    "must lie in (" PAMPC_RANGE_TEXT_(lo) ", " PAMPC_RANGE_TEXT_(hi) "]", \
    key " must lie in (" PAMPC_RANGE_TEXT_(lo) ", " PAMPC_RANGE_TEXT_(hi) "]" }
#define PAMPC_RANGE_AT_LEAST_(key, lo) \
  ::pampc::ValueRange { key, lo, ::pampc::detail::kNoBound, false, true, false, \
    "must be >= " PAMPC_RANGE_TEXT_(lo), key " must be >= " PAMPC_RANGE_TEXT_(lo) }
#define PAMPC_RANGE_ABOVE_(key, lo) \
  ::pampc::ValueRange { key, lo, ::pampc::detail::kNoBound, true, true, false, \
    "must be > " PAMPC_RANGE_TEXT_(lo), key " must be > " PAMPC_RANGE_TEXT_(lo) }
#define PAMPC_RANGE_INTEGER_(key, lo, hi) \
  ::pampc::ValueRange { key, lo, hi, false, false, true, \
    "must be an integer in [" PAMPC_RANGE_TEXT_(lo) ", " PAMPC_RANGE_TEXT_(hi) "]", \
    key " must be an integer in [" PAMPC_RANGE_TEXT_(lo) ", " PAMPC_RANGE_TEXT_(hi) "]" }

// [lo, hi]
#define PAMPC_RANGE_CLOSED(key, lo, hi) PAMPC_RANGE_CLOSED_(key, lo, hi)
// (lo, hi]
#define PAMPC_RANGE_LEFT_OPEN(key, lo, hi) PAMPC_RANGE_LEFT_OPEN_(key, lo, hi)
// [lo, inf)
#define PAMPC_RANGE_AT_LEAST(key, lo) PAMPC_RANGE_AT_LEAST_(key, lo)
// (lo, inf)
#define PAMPC_RANGE_ABOVE(key, lo) PAMPC_RANGE_ABOVE_(key, lo)
// a whole number in [lo, hi]
#define PAMPC_RANGE_INTEGER(key, lo, hi) PAMPC_RANGE_INTEGER_(key, lo, hi)
// 0 or 1 (a switch)
#define PAMPC_RANGE_FLAG(key) \
  ::pampc::ValueRange { key, 0, 1, false, false, true, "must be 0 or 1", key " must be 0 or 1" }
