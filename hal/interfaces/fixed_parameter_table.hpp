// ParameterStore over a fixed-capacity table (no heap): parameters are declared once at init
// with a default and a range; names must be string literals (or outlive the table).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "hal/interfaces/parameter_store.hpp"

namespace pampc {
namespace hal {

template <int CAPACITY>
class FixedParameterTable final : public ParameterStore {
  static_assert(CAPACITY > 0, "capacity must be positive");

 public:
  // kInvalidArgument when full, the name is empty or taken, the range is empty or the default
  // is outside it; kNonFiniteInput for a NaN default or bound (infinite bounds are allowed).
  Status declare(const char* name, double default_value, double min_value, double max_value) {
    if (name == nullptr || name[0] == '\0' || count_ >= CAPACITY || find(name) >= 0)
      return Status::kInvalidArgument;
    if (!std::isfinite(default_value) || std::isnan(min_value) || std::isnan(max_value))
      return Status::kNonFiniteInput;
    if (!(min_value <= max_value) || default_value < min_value || default_value > max_value)
      return Status::kInvalidArgument;
    entries_[count_] = Entry{name, default_value, min_value, max_value};
    ++count_;
    return Status::kOk;
  }

  Status get(const char* name, double* value) const override {
    const int i = find(name);
    if (i < 0 || value == nullptr) return Status::kInvalidArgument;
    *value = entries_[i].value;
    return Status::kOk;
  }

  Status set(const char* name, double value) override {
    const int i = find(name);
    if (i < 0) return Status::kInvalidArgument;
    if (!std::isfinite(value)) return Status::kNonFiniteInput;
    if (value < entries_[i].min_value || value > entries_[i].max_value)
      return Status::kInvalidArgument;
    entries_[i].value = value;
    ++generation_;
    return Status::kOk;
  }

  std::uint32_t generation() const override { return generation_; }
  int size() const { return count_; }
  // i-th declared name (declaration order), nullptr when out of range: for listing / dumping.
  const char* nameAt(int i) const { return (i >= 0 && i < count_) ? entries_[i].name : nullptr; }

 private:
  struct Entry {
    const char* name;
    double value;
    double min_value;
    double max_value;
  };

  int find(const char* name) const {
    if (name == nullptr) return -1;
    for (int i = 0; i < count_; ++i)
      if (std::strcmp(entries_[i].name, name) == 0) return i;
    return -1;
  }

  Entry entries_[CAPACITY] = {};
  int count_ = 0;
  std::uint32_t generation_ = 0;
};

}  // namespace hal
}  // namespace pampc
