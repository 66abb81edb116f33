#include "hal/linux/log_csv.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "hal/interfaces/ring_log_sink.hpp"
#include "hal/linux/log_drain.hpp"

namespace {

using pampc::hal::LogRecord;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

std::string readAll(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

TEST(LogCsv, HeaderAndRowHaveTheSameColumnsAndTheRowCarriesTheValues) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  LogRecord<float> r{};
  r.tick_index = 42;
  r.t_tick_s = 0.42f;
  r.est_x[3] = 1.0f;
  r.cmd_thrust_m_s2 = 9.81f;
  r.cmd_source = static_cast<std::uint8_t>(pampc::CommandSource::kHoverHold);
  r.solver_status = static_cast<std::uint8_t>(pampc::Status::kNonFiniteInput);
  r.solver_layer = static_cast<std::uint8_t>(pampc::StatusLayer::kSqp);
  r.prepare_status = static_cast<std::uint8_t>(pampc::Status::kMaxIterations);
  r.prepare_layer = static_cast<std::uint8_t>(pampc::StatusLayer::kQp);
  r.poi_u_px = -12.5f;
  r.total_us = 3530.0f;
  r.operator_mode = static_cast<std::uint8_t>(pampc::OperatorMode::kLand);
  pampc::hal::rt::writeCsvHeader(f);
  pampc::hal::rt::writeCsvRow(f, r);
  r.operator_mode = pampc::hal::kLogNoOperatorMode;
  pampc::hal::rt::writeCsvRow(f, r);
  std::stringstream text(readAll(f));
  std::fclose(f);
  std::string header, row;
  std::getline(text, header);
  std::getline(text, row);
  std::string row_modes_off;
  std::getline(text, row_modes_off);
  const auto h = split(header), c = split(row);
  ASSERT_EQ(static_cast<int>(h.size()), pampc::hal::rt::kLogCsvColumns);
  ASSERT_EQ(c.size(), h.size());
  auto col = [&](const std::string& name) {
    for (size_t i = 0; i < h.size(); ++i)
      if (h[i] == name) return c[i];
    return std::string("<missing>");
  };
  EXPECT_EQ(col("tick"), "42");
  EXPECT_NEAR(std::stod(col("t_s")), 0.42, 1e-6);
  EXPECT_NEAR(std::stod(col("qw")), 1.0, 1e-9);
  EXPECT_NEAR(std::stod(col("thrust_m_s2")), 9.81, 1e-5);
  EXPECT_EQ(col("source"), "hover_hold");
  EXPECT_EQ(col("solver_status"), "non_finite_input");
  EXPECT_EQ(col("solver_layer"), "sqp");
  EXPECT_EQ(col("prepare_status"), "max_iterations");
  EXPECT_EQ(col("prepare_layer"), "qp");
  EXPECT_NEAR(std::stod(col("poi_u_px")), -12.5, 1e-9);
  EXPECT_NEAR(std::stod(col("total_us")), 3530.0, 1e-3);
  EXPECT_EQ(col("operator_mode"), "land");
  EXPECT_EQ(split(row_modes_off).back(), "off");
}

TEST(LogDrain, WritesEveryPushedRecordAsOneRowInOrder) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  static pampc::hal::RingLogSink<double, 1024> sink;
  {
    pampc::hal::rt::LogDrain<double, 1024> drain(sink, f, 1);
    drain.start();
    for (std::uint32_t i = 0; i < 500; ++i) {
      LogRecord<double> r{};
      r.tick_index = i;
      ASSERT_TRUE(sink.pushRecord(r));
    }
    drain.stop();
    EXPECT_EQ(drain.written(), 500u);
  }
  std::stringstream text(readAll(f));
  std::fclose(f);
  std::string line;
  std::getline(text, line);  // header
  std::uint32_t expected = 0;
  while (std::getline(text, line)) {
    ASSERT_EQ(split(line).front(), std::to_string(expected));
    ++expected;
  }
  EXPECT_EQ(expected, 500u);
}

}  // namespace
