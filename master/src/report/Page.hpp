#pragma once

// The page of `sinew report`: its datasets, sections and charts, turned into
// one HTML file with web/report/template.html and the embedded libraries.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sinew/master/run/Csv.hpp"
#include "sinew/v1/wire.pb.h"

namespace sinew::master::report {

using Json = nlohmann::ordered_json;

struct Chart {
  std::string id;  // unique on the page; the test reads its view by it
  std::string title;
  std::string caption;  // what it shows and where it comes from
  Json spec;            // Vega-Lite, from web/report/specs/NAME.vl.json
};

struct Section {
  std::string id;
  std::string title;
  std::string text;  // plain text
  std::string html;  // tables made with html_table (escaped)
  std::vector<Chart> charts;
};

struct Page {
  std::string title;
  std::string subtitle;
  Json datasets = Json::object();  // name -> array of rows, shared by every chart
  std::vector<Section> sections;

  int chart_count() const;
};

// The Vega-Lite spec web/report/specs/NAME.vl.json, as built into sinew.
Json spec(const std::string& name);
Chart chart(const std::string& id, const std::string& spec_name, const std::string& title,
            const std::string& caption);

// The rows of a CSV table as objects, numbers as numbers.
Json csv_rows(const CsvTable& table);

// An HTML table; every cell is escaped. `emphasis[r][c]` (if given) bolds a cell.
std::string html_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows,
                       const std::vector<std::vector<bool>>& emphasis = {});
std::string escape_html(const std::string& text);
// A number with `digits` significant digits, as the study tables print it.
std::string format_number(double v, int digits = 4);

// The last name of a directory path ("runs/a/" gives "a"); a study's run
// (".../TREATMENT/seed_N") gives "TREATMENT/seed_N".
std::string directory_name(const std::filesystem::path& dir);

// The whole page as one HTML document.
std::string render(const Page& page);
// What render() puts into the page: title, subtitle, datasets and sections.
Json page_data(const Page& page);

// Pages of a run directory and of a study directory (RunPage.cpp, StudyPage.cpp).
Page run_page(const std::filesystem::path& dir);
Page study_page(const std::filesystem::path& dir);
// A study followed with budget (BudgetPage.cpp): dir's folders g<N>/ that
// hold a study's summary.csv, by N; and the page of them.
std::vector<std::filesystem::path> budget_folders(const std::filesystem::path& dir);
Page budget_page(const std::filesystem::path& dir);

// The run page's section on the champion's gait (Gait.cpp), id "gait":
// its joint angles, footfalls and the torso's path from dir/replay.json
// (sinew-eval --record), or how to make that file. Throws sinew::Error if
// the file is not a recording.
Section gait_section(const std::filesystem::path& dir, const v1::ChampionRecord& champion,
                     Json& datasets);
// Links dir/replay.html (sinew-eval --replay), if there is one, from the
// gait section of a page written to report_file.
void link_replay(Page& page, const std::filesystem::path& dir,
                 const std::filesystem::path& report_file);

}  // namespace sinew::master::report
