// Fuzz target: the board's parameter file reader (hal/linux/board_params.hpp) on arbitrary text.
// Contract: no crash, no sanitizer report; a file that parses also validates as a whole; a
// refused file always says why, one line per error.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/linux/board_params.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

template <typename S>
void parseOnce(const std::string& text) {
  pampc::board::BoardSettings<S> s;
  std::vector<std::string> errors;
  int keys = -1;
  const bool ok = pampc::board::parseSettings(text, "fuzz.conf", s, errors, &keys);
  if (ok) {
    std::string why;
    PAMPC_FUZZ_CHECK(pampc::board::validateSettings(s, why), "a parsed file validates");
    PAMPC_FUZZ_CHECK(errors.empty(), "a parsed file has no errors");
    PAMPC_FUZZ_CHECK(keys >= 0, "a parsed file counts its keys");
  } else {
    PAMPC_FUZZ_CHECK(!errors.empty(), "a refused file says why");
    for (const std::string& e : errors) PAMPC_FUZZ_CHECK(!e.empty(), "no empty error line");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  parseOnce<float>(text);
  parseOnce<double>(text);
  return 0;
}
