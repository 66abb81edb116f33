// The fuzz targets' oracle: a broken contract aborts with a line that says which, so libFuzzer
// saves the input as a crash (the sanitizers catch memory errors and undefined behaviour).
#pragma once

#include <cstdio>
#include <cstdlib>

#define PAMPC_FUZZ_CHECK(cond, what)                                              \
  do {                                                                            \
    if (!(cond)) {                                                                \
      std::fprintf(stderr, "fuzz contract broken: %s (%s:%d)\n", what, __FILE__, \
                   __LINE__);                                                     \
      std::abort();                                                               \
    }                                                                             \
  } while (0)
