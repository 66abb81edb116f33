// Fuzz target: the SIL's scenario reader (sim/scenario.hpp) on arbitrary YAML text.
// Contract: no crash, no sanitizer report, and every refusal is a ScenarioError with a message
// (the SIL prints it and exits 2); nothing else may escape, a YAML library error included.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "sim/scenario.hpp"
#include "tests/fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const pampc::sim::Scenario s = pampc::sim::parseScenario(text);
    PAMPC_FUZZ_CHECK(s.duration_s > 0.0, "a parsed scenario has a positive duration");
  } catch (const pampc::sim::ScenarioError& e) {
    PAMPC_FUZZ_CHECK(e.what() != nullptr && e.what()[0] != '\0', "a refusal says why");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "escaped: %s\n", e.what());
    PAMPC_FUZZ_CHECK(false, "only ScenarioError leaves parseScenario");
  }
  return 0;
}
