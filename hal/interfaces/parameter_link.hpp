// The MAVLink parameter protocol's side of the app (issue 13): a ground station lists, reads and
// sets the controller's parameters while the app runs. The link queues the requests; the app
// answers them between ticks (a set is validated on the complete set and applied whole, or not
// at all) and each answer is a PARAM_VALUE (the value in force after it), plus a STATUSTEXT
// with the reason when a set was refused. Ids: firmware/app/parameter_ids.hpp.
#pragma once

#include <cstdint>

namespace pampc {
namespace hal {

enum class ParamRequestKind : std::uint8_t { kList = 0, kRead, kSet };

struct ParamRequest {
  ParamRequestKind kind = ParamRequestKind::kList;
  char id[17] = {};      // kRead (when index < 0) / kSet: the MAVLink param_id, NUL-terminated
  int index = -1;        // kRead: the param_index, -1: by id
  double value = 0.0;    // kSet
};

template <typename S>
class ParameterLink {
 public:
  // The next request, oldest first; false when there is none (loop thread, start of a tick).
  virtual bool nextParamRequest(ParamRequest& out) = 0;
  // PARAM_VALUE of one parameter: its id, its value in force, its index and the count.
  virtual void sendParamValue(const char* id, double value, int index, int count) = 0;
  // A request that was refused (unknown id, out of range, not in flight): the reason, static.
  virtual void refuseParam(const char* id, const char* reason) = 0;

 protected:
  ~ParameterLink() = default;
};

}  // namespace hal
}  // namespace pampc
