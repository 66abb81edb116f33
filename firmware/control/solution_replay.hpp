// The fallback's first resort: the inputs of the last valid solution, replayed at their own
// time (zero-order hold per node) while the solution is younger than a maximum age.
#pragma once

#include <array>
#include <cmath>

#include "firmware/common/state_layout.hpp"
#include "firmware/common/types.hpp"

namespace pampc {

template <typename S, int N_MAX>
class SolutionReplay {
 public:
  using Input = Vec<S, kNu>;

  // The solver's planned inputs u(0..nodes-1) at spacing dt_s, node 0 at controller time t_s.
  template <typename InputAt>
  void store(const InputAt& input_at, int nodes, S dt_s, S t_s) {
    if (nodes > N_MAX) nodes = N_MAX;
    for (int i = 0; i < nodes; ++i) u_[i] = input_at(i);
    nodes_ = nodes;
    dt_s_ = dt_s;
    t_s_ = t_s;
  }

  // u gets the input planned for t_now_s: the node interval holding it, the last node beyond
  // the horizon. False (u untouched) without a solution, for a time before its node 0, or once
  // it is max_age_s old.
  bool replay(S t_now_s, S max_age_s, Input& u) const {
    const S age = t_now_s - t_s_;
    if (nodes_ < 1 || !(age >= S(0)) || !(age < max_age_s)) return false;
    int k = static_cast<int>(std::floor(age / dt_s_));
    if (k >= nodes_) k = nodes_ - 1;
    u = u_[k];
    return true;
  }

  S solutionTime() const { return t_s_; }  // node 0 of the stored solution (controller time)

 private:
  std::array<Input, N_MAX> u_{};
  int nodes_ = 0;
  S dt_s_ = S(0.1);
  S t_s_ = S(0);
};

}  // namespace pampc
