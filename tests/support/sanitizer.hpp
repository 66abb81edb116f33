// Whether this test binary runs under AddressSanitizer (clang: __has_feature; GCC:
// __SANITIZE_ADDRESS__). Tests use it to skip what ASan changes on purpose, or to fly fewer
// seeds where the sanitizer build only needs the code paths, not the statistics.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define PAMPC_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PAMPC_TEST_UNDER_ASAN 1
#endif
#endif
#ifndef PAMPC_TEST_UNDER_ASAN
#define PAMPC_TEST_UNDER_ASAN 0
#endif

#ifndef PAMPC_TEST_EMULATED
#define PAMPC_TEST_EMULATED 0  // 1 in cross builds, whose tests run under qemu-user (tests/CMakeLists.txt)
#endif

namespace pampc {
namespace test {
// Iterations of a long soak loop (the heap-free checks over thousands of ticks): all of them in
// the native release build, whose claim the test's name states; a tenth under ASan or under an
// emulator, which run the same code paths (for memory errors; on the target's instructions) ten
// to twenty times slower.
constexpr int soakIterations(int n) { return (PAMPC_TEST_UNDER_ASAN || PAMPC_TEST_EMULATED) ? n / 10 : n; }
}  // namespace test
}  // namespace pampc
