// hilnet report's page and hilnet sweep's parameter grammar.
#include "tests/unit/expect_error.h"
#include "deploy/cli/report_command.h"
#include "deploy/cli/sweep_command.h"
#include "common/config_node.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace hilnet {
namespace {

namespace fs = std::filesystem;

TEST(Report, RunDirectoryBecomesOnePageWithEmbeddedPlotsAndTheSummary) {
  const fs::path dir = fs::temp_directory_path() / ("hilnet_report_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << R"({"scenario": "s", "plant": "bearing", "metrics": {"phase_margin_deg": 31.5}, "latency_us": {"p50": 30}})";
  std::ofstream(dir / "a.png", std::ios::binary) << std::string("\x89PNG\r\n\x1a\n", 8);
  const std::string page = write_report(dir.string());
  std::stringstream ss;
  ss << std::ifstream(page).rdbuf();
  const std::string html = ss.str();
  EXPECT_NE(html.find("metrics.phase_margin_deg</td><td>31.5"), std::string::npos);
  EXPECT_NE(html.find("latency_us.p50"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,iVBORw0KGgo="), std::string::npos);  // the 8 bytes, encoded
  EXPECT_EQ(html.find("src=\"a.png\""), std::string::npos);                         // nothing links outside the page
  fs::remove_all(dir);
  EXPECT_THROW(write_report(dir.string()), ConfigError);
}

TEST(Report, ARunsPageLeadsWithItsKeyFiguresRoundedThenThePlotsInTheRunsOrder) {
  const fs::path dir = fs::temp_directory_path() / ("hilnet_report_key_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << R"({"scenario": "s", "plant": "bearing", "samples": 15000, "watchdog_trips": 0,
    "contact": true, "deadline_misses": 12, "deadline_miss_rate": 0.0008,
    "metrics": {"overshoot_pct": 20.123456789, "rise_time_s": 0.00351234, "settling_time_s": 0.0184321,
                "steady_state_error_m": 1.23456e-9},
    "latency_us": {"p50": 57.123456, "p99": 182.0, "max": 300.5},
    "plots": ["step_response.png", "a_histogram.png"]})";
  for (const char* png : {"a_histogram.png", "step_response.png", "zz_other.png"}) {
    std::ofstream(dir / png, std::ios::binary) << std::string("\x89PNG\r\n\x1a\n", 8);
  }
  const std::string page = write_report(dir.string());
  std::stringstream ss;
  ss << std::ifstream(page).rdbuf();
  const std::string html = ss.str();
  const std::size_t key = html.find("<h2>Key figures</h2>"), plots = html.find("<h2>Plots</h2>"),
                    every = html.find("<h2>Every field of summary.json</h2>");
  ASSERT_NE(key, std::string::npos);
  EXPECT_LT(key, plots);
  EXPECT_LT(plots, every);
  EXPECT_NE(html.find("<td>settling (2 %)</td><td>18.43 ms</td>"), std::string::npos) << html.substr(key, 1500);
  EXPECT_NE(html.find("<td>overshoot</td><td>20.12 %</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>loop latency</td><td>p50 57.12 us, p99 182 us, max 300.5 us</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>deadline misses</td><td>12 (0.08 %)</td>"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"alarm\"><td>watchdog trips</td><td>0, contact yes</td>"), std::string::npos);
  // The run's order (the step response first), then the rest by name.
  const std::size_t step = html.find("alt=\"step_response.png\""), hist = html.find("alt=\"a_histogram.png\""),
                    other = html.find("alt=\"zz_other.png\"");
  EXPECT_LT(step, hist);
  EXPECT_LT(hist, other);
  EXPECT_NE(other, std::string::npos);
  // The full table rounds to 6 digits.
  EXPECT_NE(html.find("metrics.overshoot_pct</td><td>20.1235"), std::string::npos);
  fs::remove_all(dir);
}

TEST(SweepParam, RangesListsAndBadInput) {
  EXPECT_EQ(parse_sweep_param("link.delay_us=0:100:400").values, (std::vector<double>{0, 100, 200, 300, 400}));
  EXPECT_EQ(parse_sweep_param("link.loss=0.1,0.2").values, (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(parse_sweep_param("x=0:0.1:0.3").values.size(), 4u);  // STOP included despite rounding
  EXPECT_ERROR(parse_sweep_param("x=0:0:1"), ConfigError, "x=0:0:1");
  EXPECT_ERROR(parse_sweep_param("x=1:1"), ConfigError, "x=1:1");
  EXPECT_ERROR(parse_sweep_param("x=a:1:2"), ConfigError, "x=a:1:2");
  EXPECT_ERROR(parse_sweep_param("=1"), ConfigError, "=1");
}

}  // namespace
}  // namespace hilnet
