// Watching a running loop from a terminal: hilnet run's progress line, and
// hilnet echo on the run's topics (issue 18, item 4). Real processes over
// DDS; the progress line needs a real terminal, which `script` gives.
#include "run_helpers.h"

#include <regex>

namespace hilnet_it {
namespace {

int watch_domain() { return 211 + static_cast<int>(::getpid() % 10); }

// The progress lines of a terminal's output: each redraw starts with \r and
// "t " (a newline on a terminal is \r\n, which is not one).
std::vector<std::string> progress_lines(const std::string& output) {
  std::vector<std::string> lines;
  for (std::size_t at = output.find("\rt "); at != std::string::npos; at = output.find("\rt ", at + 1)) {
    const std::size_t end = output.find_first_of("\r\n\033", at + 1);
    lines.push_back(output.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1));
  }
  return lines;
}

TEST(Watch, ARunOnATerminalRedrawsOneProgressLineAndAPipeGetsNone) {
  const std::string dir = run_dir("progress_tty");
  // `script` runs the command on a pseudo-terminal and copies what it printed.
  const Result tty = run("script -qec '" + kBin + "/hilnet run " + kScenarios + "bearing_step.yaml --out " + dir + "' /dev/null");
  ASSERT_EQ(tty.exit_code, 0) << tty.output;
  const std::vector<std::string> lines = progress_lines(tty.output);
  ASSERT_GE(lines.size(), 6u) << tty.output;  // 3 s at 4 redraws a second
  const std::regex line(R"(t ([0-9.]+)/3\.000 s  ([0-9]+) samples  latency p50 [0-9.]+ us p99 [0-9.]+ us  misses [0-9]+ \([0-9.]+ %\)  (.*))");
  double last_t = -1.0;
  for (const std::string& l : lines) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(l, m, line)) << "'" << l << "'";
    const double t = std::stod(m[1]);
    EXPECT_GE(t, last_t) << l;
    last_t = t;
    if (t > 0.5) EXPECT_EQ(m[3].str(), "leadlag_3_12") << l;  // bearing_step.yaml's controller, in command
  }
  EXPECT_GT(last_t, 2.0);
  EXPECT_NE(tty.output.find("overshoot"), std::string::npos) << "the summary follows the line";
  EXPECT_FALSE(fs::exists(dir + "/progress.json")) << "the run removes its progress file";

  // The counterpart: the same run with stdout on a pipe prints no line.
  const std::string piped_dir = run_dir("progress_pipe");
  const Result piped = run(kBin + "/hilnet run " + kScenarios + "bearing_step.yaml --out " + piped_dir);
  ASSERT_EQ(piped.exit_code, 0) << piped.output;
  EXPECT_TRUE(progress_lines(piped.output).empty()) << piped.output;
  EXPECT_EQ(piped.output.find('\r'), std::string::npos);
  EXPECT_NE(piped.output.find("overshoot"), std::string::npos);
}

TEST(Watch, EchoPrintsTheRunsSamplesDecodedLikeRos2TopicEcho) {
  const int domain = watch_domain();
  const std::string dir = run_dir("echo");
  const std::string on = " --domain " + std::to_string(domain);
  BackgroundRun bg("bearing_step.yaml", dir, "--set duration_s=10 --set dds.domain_id=" + std::to_string(domain));
  ASSERT_TRUE(bg.wait_started(0.5));

  // Measurements, decoded with the plant's descriptor: the A/D channel in SI
  // with its counts, the coil currents applied with their unit.
  const Result m = run(kBin + "/hilnet echo measurement" + on + " --count 3");
  EXPECT_EQ(m.exit_code, 0) << m.output;
  EXPECT_NE(m.output.find("---\nseq: "), std::string::npos) << m.output;
  EXPECT_TRUE(std::regex_search(m.output, std::regex(R"(  position: \{value: -?[0-9.e-]+, counts: -?[0-9]+\}  # m)"))) << m.output;
  EXPECT_TRUE(std::regex_search(m.output, std::regex(R"(  coil1_current: -?[0-9.e-]+  # A)"))) << m.output;
  std::size_t documents = 0;
  for (std::size_t at = m.output.find("---\n"); at != std::string::npos; at = m.output.find("---\n", at + 1)) ++documents;
  EXPECT_EQ(documents, 3u) << "--count 3";

  // The full topic name, the command the lead-lag sends.
  const Result c = run(kBin + "/hilnet echo hilnet/bearing/command" + on + " --count 2");
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find("controller_id: "), std::string::npos) << c.output;
  EXPECT_TRUE(std::regex_search(c.output, std::regex(R"(values:\n  coil1_current: -?[0-9.e-]+  # A)"))) << c.output;

  // Telemetry: the last second's latency and the decimated points.
  const Result t = run(kBin + "/hilnet echo telemetry" + on + " --count 1");
  EXPECT_EQ(t.exit_code, 0) << t.output;
  EXPECT_TRUE(std::regex_search(t.output, std::regex(R"(latency_us: \{p50: [0-9.]+, p99: [0-9.]+\})"))) << t.output;
  EXPECT_TRUE(std::regex_search(t.output, std::regex(R"(  - \{t_s: [0-9.]+, position: -?[0-9.e-]+\})"))) << t.output;

  // What is not a topic, in one line naming it; a domain with nothing on it
  // ends by itself and says so.
  const Result bad = run(kBin + "/hilnet echo measurments" + on);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("topic 'measurments': not one of hilnet's topics"), std::string::npos) << bad.output;
  const Result silent = run(kBin + "/hilnet echo measurement --domain " + std::to_string(domain == 220 ? 219 : domain + 1) +
                            " --idle-exit 1");
  EXPECT_EQ(silent.exit_code, 1) << silent.output;
  EXPECT_NE(silent.output.find("nothing on hilnet/bearing/measurement"), std::string::npos) << silent.output;
  const nlohmann::json s = bg.finish();
  EXPECT_EQ(s["watchdog_trips"], 0) << "three readers came and went";
}

}  // namespace
}  // namespace hilnet_it
