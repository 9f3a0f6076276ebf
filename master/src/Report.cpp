#include "sinew/master/Report.hpp"

#include <fstream>
#include <sstream>

#include "report/Page.hpp"
#include "sinew/common/Error.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGeneratorTag = "<meta name=\"generator\" content=\"sinew report\">";

// Refuses to replace a file that is not a report: a mistyped -o must not
// cost a run its generations.csv.
void check_replaceable(const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out, ec))
    return;
  if (!fs::is_regular_file(out, ec))
    throw ConfigError(out.string() + ": exists and is not a file; give another -o");
  std::ifstream in(out, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.find(kGeneratorTag) == std::string::npos) {
    throw ConfigError(out.string() +
                      ": exists and is not a sinew report; give another -o or remove it");
  }
}

void write_atomically(const fs::path& out, const std::string& text) {
  const fs::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f)
      throw Error(tmp.string() + ": cannot create");
    f << text;
    f.flush();
    if (!f)
      throw Error(tmp.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(out.string() + ": cannot write: " + ec.message());
  }
}

// The page of a run or a study directory, and which it is.
report::Page page_of(const fs::path& dir, std::string& kind) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw ConfigError(dir.string() + ": not a directory (give a run or a study directory)");
  if (fs::exists(dir / "generations.csv")) {
    kind = "run";
    return report::run_page(dir);
  }
  if (fs::exists(dir / "summary.csv")) {
    kind = "study";
    return report::study_page(dir);
  }
  throw ConfigError(dir.string() +
                    ": neither a run (no generations.csv) nor a study (no summary.csv)");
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
  const report::Page page = page_of(dir, result.kind);
  result.file = out.empty() ? dir / "report.html" : out;
  check_replaceable(result.file);
  const std::string html = report::render(page);
  if (html.find(kGeneratorTag) == std::string::npos)
    throw Error("the report template lacks its generator tag");
  write_atomically(result.file, html);
  result.charts = page.chart_count();
  return result;
}

ReportView report_view(const fs::path& dir, const fs::path& shown_as) {
  std::string kind;
  report::Page page = page_of(dir, kind);
  if (!shown_as.empty()) {
    page.title = (kind == "study" ? "Study " : "Run ") + report::directory_name(shown_as);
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
