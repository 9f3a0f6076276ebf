#include "sinew/master/Report.hpp"

#include <fstream>
#include <sstream>

#include "report/Page.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Pages.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGeneratorTag = "<meta name=\"generator\" content=\"sinew report\">";

}  // namespace

ReportResult write_report(const fs::path& dir, const fs::path& out) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw ConfigError(dir.string() + ": not a directory (give a run or a study directory)");
  ReportResult result;
  report::Page page;
  if (fs::exists(dir / "generations.csv")) {
    result.kind = "run";
    page = report::run_page(dir);
  } else if (fs::exists(dir / "summary.csv")) {
    result.kind = "study";
    page = report::study_page(dir);
  } else {
    throw ConfigError(dir.string() +
                      ": neither a run (no generations.csv) nor a study (no summary.csv)");
  }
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

}  // namespace sinew::master
