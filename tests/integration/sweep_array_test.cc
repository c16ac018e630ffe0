// A sweep written out as an array job, run by GNU parallel here (as a batch
// engine would elsewhere), gathered back: the same sweep as one run here.
#include "tests/integration/run_helpers.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace hilnet_it;

namespace {
const std::string kSweep = kBin + "/hilnet sweep " + kScenarios +
                           "bearing_step_lockstep.yaml --set mode=inprocess --set duration_s=0.3 "
                           "--param lockstep.latency_s=30e-6,100e-6,200e-6";

nlohmann::json json_file(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
}
}  // namespace

TEST(SweepArray, AnArrayJobRunByGnuParallelGathersToTheSweepRunHere) {
  const std::string here = run_dir("sweep_here"), array = run_dir("sweep_array");
  const Result local = run(kSweep + " --out " + here);
  ASSERT_EQ(local.exit_code, 0) << local.output;
  const Result written = run(kSweep + " --array --out " + array);
  ASSERT_EQ(written.exit_code, 0) << written.output;
  EXPECT_NE(written.output.find("sweep.sbatch"), std::string::npos) << written.output;
  EXPECT_NE(file_text(array + "/array/sweep.sbatch").find("#SBATCH --array=0-2"), std::string::npos);
  EXPECT_FALSE(fs::exists(array + "/runs")) << "--array runs nothing";
  const Result ran = run("bash " + array + "/array/parallel.sh --jobs 2");
  ASSERT_EQ(ran.exit_code, 0) << ran.output << file_text(array + "/array/parallel.log");
  const Result gathered = run(kBin + "/hilnet sweep --gather " + array);
  ASSERT_EQ(gathered.exit_code, 0) << gathered.output;
  const auto sweep = json_file(array + "/sweep.json");
  ASSERT_EQ(sweep["runs"].size(), 3u);
  EXPECT_EQ(sweep["failed_runs"], 0);
  for (const char* point : {"runs/0000", "runs/0001", "runs/0002"}) {
    const auto a = json_file(array + "/" + point + "/summary.json"), b = json_file(here + "/" + point + "/summary.json");
    ASSERT_TRUE(a.is_object() && b.is_object()) << point;
    EXPECT_EQ(a["metrics"], b["metrics"]) << point;  // lockstep: the same numbers wherever it ran
    EXPECT_EQ(a["latency_us"]["p50"], b["latency_us"]["p50"]) << point;
  }
  EXPECT_TRUE(fs::exists(array + "/sweep_metrics_final_error_peak_m.png"));
  // 0.3 s ends before the step at 0.5 s: no run has step metrics, so none is drawn.
  EXPECT_FALSE(fs::exists(array + "/sweep_metrics_overshoot_pct.png"));
  const auto missing = sweep["metrics_without_values"];
  EXPECT_NE(std::find(missing.begin(), missing.end(), "metrics.overshoot_pct"), missing.end()) << missing.dump();
}

TEST(SweepArray, APointIndexIsANumberAndAPointsLineIsNeverEvaluated) {
  const std::string array = run_dir("sweep_array_attack");
  ASSERT_EQ(run(kSweep + " --array --out " + array).exit_code, 0);
  const std::string marker = array + "/pwned";
  // An index that is a command, and a points line that holds one.
  EXPECT_EQ(run("bash " + array + "/array/run_point.sh '0; touch " + marker + "'").exit_code, 2);
  std::ofstream(array + "/array/points.tsv") << "runs/0000\tduration_s=$(touch " << marker << ")\n";
  const Result r = run("bash " + array + "/array/run_point.sh 0");
  EXPECT_NE(r.exit_code, 0);  // hilnet run refuses the value as a number
  EXPECT_NE(file_text(array + "/runs/0000/hilnet_run.log").find("duration_s"), std::string::npos)
      << file_text(array + "/runs/0000/hilnet_run.log");
  EXPECT_FALSE(fs::exists(marker)) << "a points line reached a shell";
  // The counterpart: the same line, expanded by a script that builds the
  // command as text (eval), runs the payload.
  std::ofstream(array + "/unchecked.sh") << "line=$(cut -f2 '" << array << "/array/points.tsv')\neval \"echo $line\"\n";
  run("bash " + array + "/unchecked.sh");
  EXPECT_TRUE(fs::exists(marker)) << "the payload is live when a script evaluates the line";
  fs::remove(marker);
  // A value a points line cannot hold is refused when the job is written.
  const Result tab = run(kSweep + " --set \"description=$(printf 'a\\tb')\" --array --out " + array + "_tab");
  EXPECT_NE(tab.exit_code, 0);
  EXPECT_NE(tab.output.find("a tab or line break"), std::string::npos) << tab.output;
}

TEST(SweepArray, AnArrayDirectoryNamedLikeACommandRunsOnlyItsPoints) {
  // GNU parallel hands its command to a shell: the scripts' path must reach
  // that shell as one word.
  const std::string base = run_dir("sweep_array_named"), marker = base + "/pwned";
  const std::string array = base + "/a b;touch " + marker + ";c";
  ASSERT_EQ(run(kSweep + " --array --out '" + array + "'").exit_code, 0);
  const Result ran = run("bash '" + array + "/array/parallel.sh' --jobs 2");
  EXPECT_EQ(ran.exit_code, 0) << ran.output;
  for (const char* point : {"runs/0000", "runs/0001", "runs/0002"}) EXPECT_TRUE(fs::exists(array + "/" + point + "/summary.json")) << point;
  EXPECT_FALSE(fs::exists(marker)) << "the directory's name ran as a command";
  // The counterpart: the same path given to parallel unquoted runs it.
  run("parallel '" + array + "/array/run_point.sh' ::: 0");
  EXPECT_TRUE(fs::exists(marker)) << "the payload is live when parallel's shell splits the path";
  // What Slurm's #SBATCH lines cannot hold is refused when the job is written.
  const Result percent = run(kSweep + " --array --out " + base + "/100%");
  EXPECT_NE(percent.exit_code, 0);
  EXPECT_NE(percent.output.find("cannot go into sweep.sbatch"), std::string::npos) << percent.output;
  // A plain --out that is a link to a directory with a newline in its name:
  // the scripts would hold where it leads, and so it is refused too.
  const std::string target = base + "/line\nbreak", link = base + "/plain";
  fs::create_directories(target);
  fs::create_directory_symlink(target, link);
  const Result linked = run(kSweep + " --array --out " + link);
  EXPECT_NE(linked.exit_code, 0);
  EXPECT_NE(linked.output.find("a control character cannot go into an array job's scripts"), std::string::npos) << linked.output;
  EXPECT_FALSE(fs::exists(link + "/array/parallel.sh"));
}

TEST(SweepArray, GatheredFilesCannotRunCommandsThroughThePlots) {
  // Points' summaries may come from other hosts: a key is a gnuplot title.
  const std::string array = run_dir("sweep_array_gnuplot");
  ASSERT_EQ(run(kSweep + " --array --out " + array).exit_code, 0);
  const std::string marker = array + "/pwned";
  const std::string payload = "x'\nsystem('touch " + marker + "')\n#";
  for (const char* point : {"runs/0000", "runs/0001", "runs/0002"}) {
    fs::create_directories(array + "/" + point);
    std::ofstream(array + "/" + point + "/summary.json")
        << nlohmann::json{{"metrics", {{payload, 1.0}, {"overshoot_pct", 0.1}}}}.dump();
  }
  const Result gathered = run(kBin + "/hilnet sweep --gather " + array);
  EXPECT_EQ(gathered.exit_code, 0) << gathered.output;
  EXPECT_FALSE(fs::exists(marker)) << "a summary's key ran a command";
  EXPECT_TRUE(fs::exists(array + "/sweep_metrics_overshoot_pct.png"));
  // A plan whose parameter key is the payload is refused.
  auto plan = nlohmann::json::parse(file_text(array + "/sweep_plan.json"));
  plan["params"][0]["key"] = payload;
  std::ofstream(array + "/sweep_plan.json") << plan.dump();
  const Result refused = run(kBin + "/hilnet sweep --gather " + array);
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find("a key is letters, digits"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(marker)) << "a plan's key ran a command";
  // The counterpart: the same text, unchecked in a gnuplot script, runs.
  std::ofstream(array + "/unchecked.gp") << "set title '" << payload << "'\n";
  run("gnuplot " + array + "/unchecked.gp");
  EXPECT_TRUE(fs::exists(marker)) << "the payload is live when nothing checks it";
}
