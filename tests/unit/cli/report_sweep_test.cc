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
