// Counts every heap allocation made by the process (operator new in all forms, and malloc /
// calloc / realloc where the C library allows wrapping them). Used to prove that the control
// tick allocates nothing:
//   pampc::test::AllocationScope scope;   // starts counting
//   ... hot code ...
//   EXPECT_EQ(scope.allocations(), 0u);
#pragma once

#include <cstddef>

namespace pampc {
namespace test {

std::size_t totalAllocations();  // since process start

class AllocationScope {
 public:
  AllocationScope() : start_(totalAllocations()) {}
  std::size_t allocations() const { return totalAllocations() - start_; }

 private:
  std::size_t start_;
};

// True when malloc/calloc/realloc are counted too (glibc, no sanitizer); operator new always is.
bool countsMalloc();

}  // namespace test
}  // namespace pampc
