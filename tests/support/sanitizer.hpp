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
