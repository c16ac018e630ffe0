#include "deploy/cli/sweep_array.h"

#include "common/config_node.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

// A word for a generated shell script, single-quoted: nothing in it expands.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void write_script(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  ::chmod(path.c_str(), 0755);
}

}  // namespace

namespace {

// The path the scripts will hold, checked: no control character, and (for
// sweep.sbatch's #SBATCH lines, read by Slurm, not a shell) no '"', which
// would end the path, nor '%', a file-name pattern to Slurm.
void check_script_path(const std::string& path, const std::string& dir_in) {
  for (char c : path) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      throw ConfigError("--out " + dir_in + ": a control character cannot go into an array job's scripts (" + path + ")");
    }
    if (c == '"' || c == '%') throw ConfigError("--out " + dir_in + ": a '\"' or '%' cannot go into sweep.sbatch's --output");
  }
}

}  // namespace

std::string write_array_job(const SweepPlan& plan, const std::string& dir_in, const std::string& hilnet_binary) {
  check_script_path(fs::absolute(dir_in).string(), dir_in);  // before anything is made
  fs::create_directories(dir_in);
  // What goes into the scripts is where a symlinked --out leads: checked too.
  const std::string dir = fs::canonical(dir_in).string();
  check_script_path(dir, dir_in);
  const std::string array = dir + "/array";
  fs::create_directories(array);
  std::ofstream(dir + "/sweep_plan.json") << plan_json(plan).dump(2) << "\n";

  std::ofstream points(array + "/points.tsv");
  for (std::size_t r = 0; r < plan.grid.size(); ++r) {
    points << plan.run_dirs[r];
    for (const auto& set : plan.sets[r]) {
      if (set.find_first_of("\t\n\r") != std::string::npos) {
        throw ConfigError("--set " + set + ": a tab or line break cannot go into an array job's points.tsv");
      }
      points << '\t' << set;
    }
    points << '\n';
  }
  points.close();
  const std::size_t n = plan.grid.size();

  write_script(array + "/run_point.sh",
               "#!/usr/bin/env bash\n"
               "# One point of the sweep: run_point.sh INDEX (0-based), its line in points.tsv.\n"
               "# The line is split on tabs and passed as words, never evaluated.\n"
               "set -euo pipefail\n"
               "dir=" + quoted(dir) + "\n"
               "default_hilnet=" + quoted(hilnet_binary) + "\n"
               "hilnet=\"${HILNET:-$default_hilnet}\"\n"
               "index=\"$1\"\n"
               "case \"$index\" in ''|*[!0-9]*) echo \"run_point.sh: INDEX must be a number, got '$index'\" >&2; exit 2 ;; esac\n"
               "line=$(sed -n \"$((10#$index + 1))p\" \"$dir/array/points.tsv\")\n"
               "[ -n \"$line\" ] || { echo \"run_point.sh: no point $index in $dir/array/points.tsv\" >&2; exit 2; }\n"
               "IFS=$'\\t' read -r -a fields <<< \"$line\"\n"
               "run_dir=\"${fields[0]}\"\n"
               "case \"$run_dir\" in runs/[0-9][0-9][0-9][0-9]) ;; *) echo \"run_point.sh: bad run dir '$run_dir'\" >&2; exit 2 ;; esac\n"
               "args=()\n"
               "for set in \"${fields[@]:1}\"; do args+=(--set \"$set\"); done\n"
               "mkdir -p \"$dir/$run_dir\"\n"
               "exec \"$hilnet\" run " + quoted(plan.scenario_path) + " --out \"$dir/$run_dir\" --quiet --outputs " +
                   to_string(plan.outputs) + " \"${args[@]}\" > \"$dir/$run_dir/hilnet_run.log\" 2>&1\n");

  write_script(array + "/sweep.sbatch",
               "#!/usr/bin/env bash\n"
               "# Slurm: sbatch sweep.sbatch; then hilnet sweep --gather " + quoted(dir) + "\n"
               "#SBATCH --job-name=hilnet-sweep\n"
               "#SBATCH --array=0-" + std::to_string(n - 1) + "\n"
               "#SBATCH --cpus-per-task=" + std::string(plan.mode == RunMode::kInprocess ? "1" : "2") + "\n"
               "#SBATCH --output=\"" + array + "/slurm-%A_%a.log\"\n"
               "exec " + quoted(array + "/run_point.sh") + " \"$SLURM_ARRAY_TASK_ID\"\n");

  write_script(array + "/parallel.sh",
               "#!/usr/bin/env bash\n"
               "# GNU parallel: parallel.sh [--jobs N] [--sshloginfile HOSTS] (hosts share this directory and\n"
               "# the hilnet install at the same path); then hilnet sweep --gather " + quoted(dir) + "\n"
               "set -euo pipefail\n"
               // -q: parallel hands its command to a shell (here and on every
               // --sshloginfile host); quoted, the path stays one word there.
               "exec parallel -q --halt never --joblog " + quoted(array + "/parallel.log") + " \"$@\" " +
                   quoted(array + "/run_point.sh") + " ::: $(seq 0 " + std::to_string(n - 1) + ")\n");

  return std::to_string(n) + " points in " + array + ": sbatch " + array + "/sweep.sbatch, or " + array +
         "/parallel.sh [--jobs N] [--sshloginfile HOSTS]; then hilnet sweep --gather " + dir;
}

}  // namespace hilnet
