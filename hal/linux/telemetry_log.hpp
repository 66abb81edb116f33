// The board's telemetry: each record of the app (hal/interfaces/telemetry_sink.hpp) goes to
// the link (PAMPC_TELEMETRY to the ground station, when there is one) and into a lock-free ring
// that a non-real-time thread writes as CSV rows to the on-board telemetry log, like the tick
// log (log_drain.hpp). Columns: tick, t_s, operator_mode, source, solver_status, solver_layer,
// fallback_reasons, qp_iterations, feedback_us, prepare_us, total_us, plan_points, plan_dt_s,
// then per plan point k = 0..7: px{k}_m, py{k}_m, pz{k}_m (world ENU), poi_u{k}_px, poi_v{k}_px
// (NaN: none / not in front of the camera).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>

#include "hal/interfaces/spsc_ring.hpp"
#include "hal/interfaces/telemetry_sink.hpp"

namespace pampc {
namespace hal {
namespace rt {

inline int writeTelemetryCsvHeader(std::FILE* out) {
  int n = std::fprintf(out, "tick,t_s,operator_mode,source,solver_status,solver_layer,fallback_reasons,"
                            "qp_iterations,feedback_us,prepare_us,total_us,plan_points,plan_dt_s");
  for (int k = 0; k < TelemetryRecord<double>::kPlanPoints; ++k)
    n += std::fprintf(out, ",px%d_m,py%d_m,pz%d_m,poi_u%d_px,poi_v%d_px", k, k, k, k, k);
  return n + std::fprintf(out, "\n");
}

template <typename S>
int writeTelemetryCsvRow(std::FILE* out, const TelemetryRecord<S>& r) {
  int n = std::fprintf(out, "%u,%.6f,%u,%u,%u,%u,%u,%u,%.3f,%.3f,%.3f,%u,%.6g", static_cast<unsigned>(r.tick_index),
                       static_cast<double>(r.t_s), static_cast<unsigned>(r.operator_mode),
                       static_cast<unsigned>(r.cmd_source), static_cast<unsigned>(r.solver_status),
                       static_cast<unsigned>(r.solver_layer), static_cast<unsigned>(r.fallback_reasons),
                       static_cast<unsigned>(r.qp_iterations), static_cast<double>(r.feedback_us),
                       static_cast<double>(r.prepare_us), static_cast<double>(r.total_us),
                       static_cast<unsigned>(r.plan_points), static_cast<double>(r.plan_dt_s));
  for (int k = 0; k < TelemetryRecord<S>::kPlanPoints; ++k)
    n += std::fprintf(out, ",%.6g,%.6g,%.6g,%.6g,%.6g", static_cast<double>(r.plan_position_m[k][0]),
                      static_cast<double>(r.plan_position_m[k][1]), static_cast<double>(r.plan_position_m[k][2]),
                      static_cast<double>(r.plan_poi_u_px[k]), static_cast<double>(r.plan_poi_v_px[k]));
  return n + std::fprintf(out, "\n");
}

// The app's TelemetrySink on the board: forwards to `link` (may be null) and pushes into the
// ring; the drain thread writes the log. Static object (it holds N records).
template <typename S, std::uint32_t N>
class BoardTelemetry final : public TelemetrySink<S> {
 public:
  explicit BoardTelemetry(TelemetrySink<S>* link = nullptr) : link_(link) {}
  void setLink(TelemetrySink<S>* link) { link_ = link; }
  void pushTelemetry(const TelemetryRecord<S>& r) override {
    if (link_ != nullptr) link_->pushTelemetry(r);
    if (logging_) (void)ring_.push(r);
  }
  // The drain thread: writes every record pushed while it runs to `out`. Start before
  // acquireRealTime(lock_memory), as LogDrain.
  void startLog(std::FILE* out, int poll_ms = 50) {
    if (thread_.joinable() || out == nullptr) return;
    out_ = out;
    poll_ms_ = poll_ms;
    writeTelemetryCsvHeader(out_);
    running_.store(true);
    logging_ = true;
    thread_ = std::thread([this] {
      while (running_.load()) {
        drain();
        std::this_thread::sleep_for(std::chrono::milliseconds(poll_ms_));
      }
    });
  }
  void stopLog() {
    if (!thread_.joinable()) return;
    running_.store(false);
    thread_.join();
    drain();
    std::fflush(out_);
  }
  ~BoardTelemetry() { stopLog(); }
  std::uint32_t droppedRecords() const { return ring_.dropped(); }
  std::uint64_t written() const { return written_.load(); }

 private:
  void drain() {
    TelemetryRecord<S> r;
    while (ring_.pop(r)) {
      writeTelemetryCsvRow(out_, r);
      written_.fetch_add(1);
    }
    std::fflush(out_);
  }
  TelemetrySink<S>* link_;
  SpscRing<TelemetryRecord<S>, N> ring_;
  std::FILE* out_ = nullptr;
  int poll_ms_ = 50;
  bool logging_ = false;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> written_{0};
  std::thread thread_;
};

}  // namespace rt
}  // namespace hal
}  // namespace pampc
