// hilnet sweep --array: a sweep written out for a batch engine instead of run
// here. Every point is one `hilnet run`; the engine runs them where it will
// and `hilnet sweep --gather DIR` makes the sweep's files from their
// summaries. Not real-time safe.
#pragma once

#include "deploy/cli/sweep_command.h"

#include <string>

namespace hilnet {

// DIR/sweep_plan.json and DIR/array/: points.tsv (a point per line: its run
// directory, then its --set values, tab-separated), run_point.sh INDEX (runs
// one point; reads the line, never evaluates it), sweep.sbatch (Slurm,
// sbatch --array) and parallel.sh (GNU parallel, here or over
// --sshloginfile hosts that share DIR and the hilnet install). Returns what
// to run. Throws ConfigError for a value a points line cannot hold.
std::string write_array_job(const SweepPlan& plan, const std::string& dir, const std::string& hilnet_binary);

}  // namespace hilnet
