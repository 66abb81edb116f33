#include "hal/interfaces/fixed_parameter_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using pampc::Status;
using pampc::hal::FixedParameterTable;

TEST(FixedParameterTable, ReturnsTheDeclaredDefaultAndAcceptsAValueInRange) {
  FixedParameterTable<4> t;
  ASSERT_EQ(t.declare("Q_perception", 20.0, 0.0, 1e6), Status::kOk);
  double v = -1;
  ASSERT_EQ(t.get("Q_perception", &v), Status::kOk);
  EXPECT_EQ(v, 20.0);
  EXPECT_EQ(t.generation(), 0u);
  ASSERT_EQ(t.set("Q_perception", 5.0), Status::kOk);
  ASSERT_EQ(t.get("Q_perception", &v), Status::kOk);
  EXPECT_EQ(v, 5.0);
  EXPECT_EQ(t.generation(), 1u);
}

TEST(FixedParameterTable, RefusesUnknownNonFiniteAndOutOfRangeValuesAndKeepsTheOldOne) {
  FixedParameterTable<4> t;
  ASSERT_EQ(t.declare("max_thrust", 19.62, 0.0, 100.0), Status::kOk);
  EXPECT_EQ(t.set("max_thrus", 10.0), Status::kInvalidArgument);
  EXPECT_EQ(t.set("max_thrust", std::nan("")), Status::kNonFiniteInput);
  EXPECT_EQ(t.set("max_thrust", std::numeric_limits<double>::infinity()), Status::kNonFiniteInput);
  EXPECT_EQ(t.set("max_thrust", -1.0), Status::kInvalidArgument);
  EXPECT_EQ(t.set("max_thrust", 100.5), Status::kInvalidArgument);
  double v = 0;
  ASSERT_EQ(t.get("max_thrust", &v), Status::kOk);
  EXPECT_EQ(v, 19.62);
  EXPECT_EQ(t.generation(), 0u);
  EXPECT_EQ(t.get("nope", &v), Status::kInvalidArgument);
}

TEST(FixedParameterTable, RefusesBadDeclarationsAndCapacityOverflow) {
  FixedParameterTable<2> t;
  EXPECT_EQ(t.declare("", 1.0, 0.0, 2.0), Status::kInvalidArgument);
  EXPECT_EQ(t.declare("a", 3.0, 0.0, 2.0), Status::kInvalidArgument);    // default out of range
  EXPECT_EQ(t.declare("a", 1.0, 2.0, 0.0), Status::kInvalidArgument);    // empty range
  EXPECT_EQ(t.declare("a", std::nan(""), 0.0, 2.0), Status::kNonFiniteInput);
  EXPECT_EQ(t.declare("a", 1.0, 0.0, 2.0), Status::kOk);
  EXPECT_EQ(t.declare("a", 1.0, 0.0, 2.0), Status::kInvalidArgument);    // duplicate
  EXPECT_EQ(t.declare("b", 1.0, -std::numeric_limits<double>::infinity(), 2.0), Status::kOk);
  EXPECT_EQ(t.declare("c", 1.0, 0.0, 2.0), Status::kInvalidArgument);    // full
  EXPECT_EQ(t.size(), 2);
  EXPECT_STREQ(t.nameAt(1), "b");
  EXPECT_EQ(t.nameAt(2), nullptr);
}

}  // namespace
