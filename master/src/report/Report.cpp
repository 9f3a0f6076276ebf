#include "sinew/master/report/Report.hpp"

#include <fstream>
#include <sstream>

#include "report/Page.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Pages.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/master/study/StudyFiles.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGeneratorTag = "<meta name=\"generator\" content=\"sinew report\">";

// The page of a run or a study directory, and which it is.
report::Page page_of(const fs::path& dir, std::string& kind) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw ConfigError(dir.string() + ": not a directory (give a run or a study directory)");
  if (fs::exists(RunFiles(dir).generations())) {
    kind = "run";
    return report::run_page(dir);
  }
  if (fs::exists(StudyFiles(dir).summary())) {
    kind = "study";
    return report::study_page(dir);
  }
  if (!report::budget_folders(dir).empty()) {
    kind = "budget";
    return report::budget_page(dir);
  }
  throw ConfigError(dir.string() +
                    ": neither a run (no generations.csv), a study (no summary.csv) nor a "
                    "study by budget (no g<N>/summary.csv)");
}

void replace_all(std::string& text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); !from.empty() && at != std::string::npos;
       at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
}

ReportView view_of(const report::Page& page, std::string kind) {
  return {std::move(kind), report::render(page), report::page_data(page).dump(),
          page.chart_count()};
}

}  // namespace

ReportResult write_report(const fs::path& dir, const fs::path& out) {
  ReportResult result;
  report::Page page = page_of(dir, result.kind);
  result.file = out.empty() ? dir / "report.html" : out;
  if (result.kind == "run")
    report::link_replay(page, dir, result.file);
  const std::string html = report::render(page);
  if (html.find(kGeneratorTag) == std::string::npos)
    throw Error("the report template lacks its generator tag");
  // A mistyped -o must not cost a run its generations.csv.
  pages::replace_file(result.file, html, kGeneratorTag, "a sinew report",
                      "give another -o or remove it");
  result.charts = page.chart_count();
  return result;
}

ReportView report_view(const fs::path& dir, const fs::path& shown_as) {
  std::string kind;
  report::Page page = page_of(dir, kind);
  if (!shown_as.empty()) {
    page.title = (kind == "run" ? "Run " : "Study ") + report::directory_name(shown_as) +
                 (kind == "budget" ? " by budget" : "");
    for (auto& section : page.sections)
      replace_all(section.text, dir.string(), shown_as.string());
  }
  return view_of(page, kind);
}

ReportView report_notice(const std::string& title, const std::string& note) {
  report::Page page;
  page.title = title;
  page.sections.push_back({"notice", "Not yet", note, "", {}});
  return view_of(page, "notice");
}

}  // namespace sinew::master
