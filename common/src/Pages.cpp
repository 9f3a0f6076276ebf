#include "sinew/common/Pages.hpp"

#include <fstream>

#include "sinew/common/Error.hpp"

namespace sinew::pages {

namespace fs = std::filesystem;

std::string_view find_asset(std::span<const EmbeddedAsset> table, std::string_view name,
                            const std::string& none) {
  for (const auto& a : table) {
    if (a.name != nullptr && name == a.name)
      return {a.begin, static_cast<std::size_t>(a.end - a.begin)};
  }
  if (table.empty())
    throw Error(none);
  throw Error("no asset named " + std::string(name) + " in this program");
}

std::string fill(std::string_view page_template,
                 std::span<const std::pair<const char*, std::string>> parts,
                 const std::string& what) {
  std::string html;
  std::size_t pos = 0;
  for (const auto& [marker, value] : parts) {
    const auto at = page_template.find(marker, pos);
    if (at == std::string_view::npos)
      throw Error(what + " has no " + marker);
    html.append(page_template.substr(pos, at - pos));
    html += value;
    pos = at + std::string_view(marker).size();
  }
  html.append(page_template.substr(pos));
  return html;
}

void replace_file(const fs::path& file, const std::string& text, const std::string& tag,
                  const std::string& kind, const std::string& hint) {
  std::error_code ec;
  if (fs::exists(file, ec)) {
    if (!fs::is_regular_file(file, ec))
      throw ConfigError(file.string() + ": exists and is not a file; " + hint);
    std::ifstream in(file, std::ios::binary);
    std::string head(4096, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    if (head.find(tag) == std::string::npos)
      throw ConfigError(file.string() + ": exists and is not " + kind + "; " + hint);
  }
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f)
      throw Error(tmp.string() + ": cannot create");
    f << text;
    f.flush();
    if (!f)
      throw Error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(file.string() + ": cannot write: " + ec.message());
  }
}

}  // namespace sinew::pages
