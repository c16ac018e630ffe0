#include "deploy/cli/report_command.h"

#include "common/config_node.h"
#include "common/untrusted_text.h"
#include "deploy/cli/key_figures.h"
#include "deploy/cli/sweep_command.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const auto b0 = static_cast<unsigned char>(bytes[i]);
    const auto b1 = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0u;
    const auto b2 = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0u;
    const unsigned v = (b0 << 16) | (b1 << 8) | b2;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[v & 63] : '=';
  }
  return out;
}

// Text and attribute values (file names go into attributes).
std::string escape(const std::string& s) { return untrusted::for_html(s); }

// A field as the table shows it: a real number to 6 significant digits
// (summary.json keeps every digit).
std::string text_of(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  if (v.is_number_float()) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", v.get<double>());
    return text;
  }
  return v.dump();
}

// The plots in reading order: as the run listed them (the plant's, then the
// latency's, then the loop transmission), then any other PNG by name.
std::string images(const fs::path& dir, const nlohmann::json& listed) {
  std::vector<fs::path> pngs, others;
  if (listed.is_array()) {
    for (const auto& name : listed) {
      // Only a plain file name of this directory: a summary is a file anyone may have edited.
      if (!name.is_string()) continue;
      const fs::path p = dir / name.get<std::string>();
      if (p.filename() == name.get<std::string>() && p.extension() == ".png" && fs::is_regular_file(p) &&
          std::find(pngs.begin(), pngs.end(), p) == pngs.end()) {
        pngs.push_back(p);
      }
    }
  }
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png" && std::find(pngs.begin(), pngs.end(), e.path()) == pngs.end()) others.push_back(e.path());
  }
  std::sort(others.begin(), others.end());
  pngs.insert(pngs.end(), others.begin(), others.end());
  std::string o;
  for (const auto& p : pngs) {
    o += "<figure><img src=\"data:image/png;base64," + base64(read_file(p)) + "\" alt=\"" + escape(p.filename().string()) +
         "\"><figcaption>" + escape(p.filename().string()) + "</figcaption></figure>\n";
  }
  return o;
}

// A CSV file as an HTML table.
std::string csv_table(const fs::path& path) {
  std::ifstream in(path);
  std::string o = "<table>\n", line;
  for (bool header = true; std::getline(in, line); header = false) {
    o += "<tr>";
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) o += (header ? "<th>" : "<td>") + escape(cell) + (header ? "</th>" : "</td>");
    o += "</tr>\n";
  }
  return o + "</table>\n";
}

const char* kStyle =
    "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
    "table{border-collapse:collapse;font-size:0.85em;margin:1em 0;display:block;overflow-x:auto}"
    "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}th{background:#eee}"
    "td:first-child{text-align:left}img{max-width:100%}figure{margin:1em 0}"
    "table.key{font-size:1em}table.key td{text-align:left}tr.alarm td{background:#fdd;font-weight:bold}</style>\n";

}  // namespace

std::string write_report(const std::string& dir_text) {
  const fs::path dir(dir_text);
  const bool run = fs::exists(dir / "summary.json"), sweep = fs::exists(dir / "sweep.csv");
  if (!run && !sweep) throw ConfigError(dir_text + ": neither a run (summary.json) nor a sweep (sweep.csv) directory");
  std::string html = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>hilnet report: " + escape(dir_text) +
                     "</title>\n" + kStyle + "</head><body>\n";
  if (run) {
    std::ifstream in(dir / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(in);
    html += "<h1>Run " + escape(s.value("scenario", std::string("?"))) + "</h1>\n<p>" + escape(dir_text) + " &mdash; " +
            escape(s.value("plant", std::string(""))) + ", " + escape(s.value("controller", std::string(""))) + ", " +
            escape(s.value("mode", std::string(""))) + " over " + escape(s.value("transport", std::string(""))) + "</p>\n";
    html += "<h2>Key figures</h2>\n<table class=\"key\">\n";
    std::vector<KeyFigure> figures;
    try {
      figures = key_figures(s);
    } catch (const nlohmann::json::exception&) {
      // A summary edited by hand: the full table below still shows it.
      figures.push_back({"key figures", "not readable from this summary.json", true});
    }
    for (const KeyFigure& f : figures) {
      html += std::string("<tr") + (f.alarm ? " class=\"alarm\"" : "") + "><td>" + escape(f.label) + "</td><td>" + escape(f.value) +
              "</td></tr>\n";
    }
    html += "</table>\n<h2>Plots</h2>\n" + images(dir, s.contains("plots") ? s["plots"] : nlohmann::json()) +
            "<h2>Every field of summary.json</h2>\n<table><tr><th>field</th><th>value</th></tr>\n";
    for (const auto& [k, v] : scalar_fields(s)) html += "<tr><td>" + escape(k) + "</td><td>" + escape(text_of(v)) + "</td></tr>\n";
    html += "</table>\n";
    if (fs::exists(dir / "bode.csv")) html += "<h2>Loop transmission (bode.csv)</h2>\n" + csv_table(dir / "bode.csv");
  } else {
    html += "<h1>Sweep " + escape(dir_text) + "</h1>\n<h2>Plots</h2>\n" + images(dir, nlohmann::json()) +
            "<h2>sweep.csv</h2>\n" + csv_table(dir / "sweep.csv");
  }
  html += "</body></html>\n";
  const std::string out = (dir / "report.html").string();
  std::ofstream(out) << html;
  return out;
}

}  // namespace hilnet
