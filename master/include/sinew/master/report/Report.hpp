#pragma once

#include <filesystem>
#include <string>

namespace sinew::master {

struct ReportResult {
  std::string kind;  // "run", "study" or "budget"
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

// The page write_report would write for `dir`, kept in memory, for the live
// dashboard (docs/dashboard.md): its HTML, and its data alone as JSON (title,
// subtitle, datasets, sections with their charts' specs) for a page that
// draws itself again as the run goes on. `shown_as`, if not empty, is the
// directory the page names instead of `dir` (a study's summaries written
// elsewhere). Throws as write_report does.
struct ReportView {
  std::string kind;  // "run", "study", "budget" or "notice"
  std::string html;
  std::string data;
  int charts = 0;
};
ReportView report_view(const std::filesystem::path& dir,
                       const std::filesystem::path& shown_as = {});
// A page of the report's look with a title and a note, nothing to draw yet.
ReportView report_notice(const std::string& title, const std::string& note);

}  // namespace sinew::master
