// hilnet report DIR: one self-contained HTML page (plots embedded) of a run
// directory (summary.json, its plots, bode.json) or a sweep directory
// (sweep.csv, its plots). Not real-time safe.
#pragma once

#include <string>

namespace hilnet {

// Writes DIR/report.html and returns its path.
std::string write_report(const std::string& dir);

}  // namespace hilnet
