// The SIL flight with room for two points of interest (poi.clusters = 2): its own translation
// unit, so that this instantiation of the controller compiles beside the K = 1 one.
#include "sim/sil_flight.hpp"

namespace pampc {
namespace sim {
namespace flight {
template RunResult fly<ClusterController>(const Scenario&, const RunOptions&);
}  // namespace flight
}  // namespace sim
}  // namespace pampc
