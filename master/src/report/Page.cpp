#include "report/Page.hpp"

#include <charconv>
#include <cstdio>

#include "report/Assets.hpp"
#include "sinew/common/Error.hpp"

namespace sinew::master::report {
namespace {

// A library's code as it goes inside a <script> element: without its source
// map comment (the map is not shipped), and with no "</script" in it.
std::string inline_script(std::string_view code) {
  std::string out(code);
  const auto map = out.rfind("//# sourceMappingURL=");
  if (map != std::string::npos)
    out.erase(map);
  for (auto at = out.find("</script"); at != std::string::npos; at = out.find("</script", at))
    out.replace(at, 2, "<\\/");
  return out + "\n;\n";
}

// JSON as it goes inside <script type="application/json">: every '<' (only
// ever inside a string) as \u003c, so no "</script>" or "<!--" can end it.
std::string inline_json(const Json& json) {
  const std::string text = json.dump(-1, ' ', false, Json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

Json cell_value(const std::string& cell) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (!cell.empty() && ec == std::errc() && end == cell.data() + cell.size())
    return v;
  return cell;
}

}  // namespace

std::string_view asset(std::string_view name) {
  return pages::find_asset({kEmbeddedAssets, kEmbeddedAssetCount}, name,
                           "this sinew was built without reports (SINEW_REPORT=OFF): run "
                           "scripts/setup.sh and build again");
}

std::string directory_name(const std::filesystem::path& dir) {
  auto p = std::filesystem::absolute(dir).lexically_normal();
  if (p.filename().empty())
    p = p.parent_path();
  const std::string name = p.filename().string();
  if (name.starts_with("seed_") && !p.parent_path().filename().empty())
    return p.parent_path().filename().string() + "/" + name;
  return name;
}

int Page::chart_count() const {
  int n = 0;
  for (const auto& s : sections)
    n += static_cast<int>(s.charts.size());
  return n;
}

Json spec(const std::string& name) {
  return Json::parse(asset("spec/" + name));
}

Chart chart(const std::string& id, const std::string& spec_name, const std::string& title,
            const std::string& caption) {
  return Chart{id, title, caption, spec(spec_name)};
}

Json csv_rows(const CsvTable& table) {
  Json rows = Json::array();
  for (const auto& row : table.rows) {
    Json r = Json::object();
    for (std::size_t c = 0; c < table.header.size() && c < row.size(); ++c)
      r[table.header[c]] = cell_value(row[c]);
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string escape_html(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string format_number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string html_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows,
                       const std::vector<std::vector<bool>>& emphasis) {
  std::string out = "<table><thead><tr>";
  for (const auto& h : header)
    out += "<th>" + escape_html(h) + "</th>";
  out += "</tr></thead><tbody>";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    out += "<tr>";
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      const bool bold = r < emphasis.size() && c < emphasis[r].size() && emphasis[r][c];
      out += std::string(bold ? "<td class=\"significant\">" : "<td>") + escape_html(rows[r][c]) +
             "</td>";
    }
    out += "</tr>";
  }
  return out + "</tbody></table>";
}

Json page_data(const Page& page) {
  Json data = Json::object();
  data["title"] = page.title;
  data["subtitle"] = page.subtitle;
  data["datasets"] = page.datasets;
  data["sections"] = Json::array();
  for (const auto& s : page.sections) {
    Json section = {{"id", s.id}, {"title", s.title}, {"text", s.text}, {"html", s.html}};
    section["charts"] = Json::array();
    for (const auto& c : s.charts) {
      section["charts"].push_back(
          {{"id", c.id}, {"title", c.title}, {"caption", c.caption}, {"spec", c.spec}});
    }
    data["sections"].push_back(std::move(section));
  }
  return data;
}

std::string render(const Page& page) {
  const Json data = page_data(page);
  std::string libraries;
  for (const char* lib : {"vega", "vega-lite", "vega-embed"})
    libraries += inline_script(asset(lib));
  // The markers, each once, in this order; the text between them as it is.
  const std::pair<const char*, std::string> parts[] = {{"@SINEW_TITLE@", escape_html(page.title)},
                                                       {"@SINEW_LIBRARIES@", libraries},
                                                       {"@SINEW_DATA@", inline_json(data)}};
  return pages::fill(asset("template"), parts, "the report template");
}

}  // namespace sinew::master::report
