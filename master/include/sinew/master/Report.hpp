#pragma once

#include <filesystem>
#include <string>

namespace sinew::master {

struct ReportResult {
  std::string kind;  // "run" or "study"
  int charts = 0;
  std::filesystem::path file;
};

// Writes one self-contained HTML page (docs/report.md) about `dir`: a run
// directory (it holds generations.csv) or a study directory (summary.csv
// and curves.csv, written by `sinew experiment`). The page carries its own
// data, Vega-Lite specs and the browser libraries, so it opens offline and
// can be mailed. `out` empty: dir/report.html. The file is written
// atomically; an existing file is replaced only if it is a sinew report.
// Throws ConfigError naming the directory or file if `dir` is neither, or
// `out` is another kind of file; sinew::Error if a file cannot be read or
// written.
ReportResult write_report(const std::filesystem::path& dir, const std::filesystem::path& out);

}  // namespace sinew::master
