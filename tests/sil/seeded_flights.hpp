// Seeded SIL flights for the test suites: fly a list of scenarios (name + --set overrides +
// perception mode) on two threads, seed overrides, and mean with a 95 % interval over seeds.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/sil_runner.hpp"

namespace pampc {
namespace sim {
namespace test {

inline std::string scenarioPath(const std::string& name) {
  return std::string(PAMPC_SOURCE_DIR) + "/sim/scenarios/" + name + ".yaml";
}

struct Flight {
  std::string scenario;
  PerceptionMode mode;
  std::vector<std::string> sets;
};

// Calls job(i) for i in [0, n) on two threads (the machines have two cores), each index once.
template <class Job>
void onTwoThreads(std::size_t n, Job job) {
  std::mutex m;
  std::size_t next = 0;
  auto worker = [&] {
    for (;;) {
      std::size_t i;
      {
        std::lock_guard<std::mutex> lock(m);
        if (next >= n) return;
        i = next++;
      }
      job(i);
    }
  };
  std::thread a(worker), b(worker);
  a.join();
  b.join();
}

// Flies every flight of the list on two threads; results in list order.
inline std::vector<Summary> flyAll(const std::vector<Flight>& flights) {
  std::vector<Summary> out(flights.size());
  std::vector<std::string> errors(flights.size());
  onTwoThreads(flights.size(), [&](std::size_t i) {
    RunOptions opt;
    opt.mode = flights[i].mode;
    try {
      out[i] = runScenario(loadScenario(scenarioPath(flights[i].scenario), flights[i].sets), opt).summary;
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  });
  for (std::size_t i = 0; i < flights.size(); ++i) EXPECT_EQ(errors[i], "") << flights[i].scenario;
  return out;
}

inline std::vector<std::string> withSeed(std::vector<std::string> sets, int seed) {
  sets.push_back("seed=" + std::to_string(seed));
  return sets;
}

// Mean and 95 % half-width (Student t) of at least two values.
struct MeanCi {
  double mean = 0, half = 0;
};
inline MeanCi meanCi(const std::vector<double>& v) {
  static const double kT975[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262};  // dof 1..9
  MeanCi r;
  const std::size_t n = v.size();
  if (n < 2) return {n ? v[0] : 0.0, 1e300};
  for (double x : v) r.mean += x;
  r.mean /= static_cast<double>(n);
  double var = 0;
  for (double x : v) var += (x - r.mean) * (x - r.mean);
  var /= static_cast<double>(n - 1);
  const double t = n - 2 < sizeof kT975 / sizeof kT975[0] ? kT975[n - 2] : 2.2;
  r.half = t * std::sqrt(var / static_cast<double>(n));
  return r;
}

}  // namespace test
}  // namespace sim
}  // namespace pampc
