#include "ReplayPage.hpp"

#include <google/protobuf/util/json_util.h>

#include <string_view>
#include <utility>

#include "ReplayAssets.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Pages.hpp"

namespace sinew::worker::replay {
namespace {

namespace fs = std::filesystem;

std::string_view asset(std::string_view name) {
  return pages::find_asset({kEmbeddedAssets, kEmbeddedAssetCount}, name,
                           "this sinew-eval was built without replay pages (SINEW_REPORT=OFF): "
                           "run scripts/setup.sh and build again");
}

std::string base64(std::string_view in) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 |
                       static_cast<unsigned char>(in[i + 1]) << 8 |
                       static_cast<unsigned char>(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6)
      out += kDigits[(v >> s) & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size())
      v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < in.size() ? kDigits[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// A module as an import map gives it: a data: URL (a page opened from a file
// may load nothing else, and data: modules need no server).
std::string module_url(std::string_view code) {
  return "data:text/javascript;base64," + base64(code);
}

// three.module.js imports the core as './three.core.js', which no data: URL
// can resolve: it becomes the bare name the import map gives the core.
std::string three_module() {
  std::string code(asset("three"));
  const std::string from = "'./three.core.js'";
  std::size_t n = 0;
  for (auto at = code.find(from); at != std::string::npos; at = code.find(from, at)) {
    code.replace(at, from.size(), "'three/core'");
    ++n;
  }
  if (n == 0)
    throw Error("three.module.js does not import './three.core.js': update ReplayPage.cpp");
  return code;
}

// Text inside a <script> element: no "</script" (only ever in strings there).
std::string inline_script(std::string text) {
  for (auto at = text.find("</"); at != std::string::npos; at = text.find("</", at))
    text.replace(at, 2, "<\\/");
  return text;
}

}  // namespace

std::string json(const v1::Recording& recording) {
  std::string text;
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  const auto status = google::protobuf::util::MessageToJsonString(recording, &text, opts);
  if (!status.ok())
    throw Error("cannot print the recording as JSON: " + std::string(status.message()));
  return text;
}

std::string page(const v1::Recording& recording) {
  const std::string imports = "{\"imports\": {\"three\": \"" + module_url(three_module()) +
                              "\", \"three/core\": \"" + module_url(asset("three-core")) +
                              "\", \"three/addons/controls/OrbitControls.js\": \"" +
                              module_url(asset("orbit-controls")) + "\"}}";
  std::string title = recording.config_name() + " replay";
  std::string escaped;
  for (const char c : title)
    escaped += c == '<' ? std::string("&lt;") : c == '&' ? std::string("&amp;") : std::string(1, c);
  // Recording JSON inside <script type="application/json">: '<' only ever
  // appears in its strings, where \u003c means the same.
  std::string data;
  for (const char c : json(recording))
    data += c == '<' ? std::string("\\u003c") : std::string(1, c);
  const std::pair<const char*, std::string> parts[] = {
      {"@SINEW_TITLE@", escaped},
      {"@SINEW_IMPORTMAP@", imports},
      {"@SINEW_DATA@", data},
      {"@SINEW_APP@", inline_script(std::string(asset("app")))}};
  const std::string html = pages::fill(asset("template"), parts, "the replay template");
  if (html.find(kPageTag) == std::string::npos)
    throw Error("the replay template lacks its generator tag");
  return html;
}

void write_file(const fs::path& file, const std::string& text, const std::string& tag) {
  pages::replace_file(file, text, tag, "a file sinew-eval wrote", "give another name or remove it");
}

}  // namespace sinew::worker::replay
