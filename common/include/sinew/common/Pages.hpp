#pragma once

// What `sinew report` and `sinew-eval --replay` share to make one
// self-contained HTML file: files built into the program
// (master/cmake/EmbedAssets.cmake), a template's markers filled in, and the
// page written over no file but one of its own kind.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>

namespace sinew::pages {

// One file built into the program: its bytes are [begin, end).
struct EmbeddedAsset {
  const char* name;
  const char* begin;
  const char* end;
};

// The asset of that name in `table`. Throws sinew::Error: `none` if the
// table is empty (the program was built without its pages), else naming it.
std::string_view find_asset(std::span<const EmbeddedAsset> table, std::string_view name,
                            const std::string& none);

// `page_template` with each marker replaced by its text; the markers appear
// once each, in this order. Throws sinew::Error naming `what` and the marker
// if one is missing.
std::string fill(std::string_view page_template,
                 std::span<const std::pair<const char*, std::string>> parts,
                 const std::string& what);

// Writes `text` to `file` atomically (a temporary beside it, then a rename).
// An existing file is replaced only if its first 4 KiB hold `tag`, the mark
// of a file this program wrote; otherwise a ConfigError "FILE: exists and is
// not KIND; HINT", so a mistyped path costs nothing. I/O failures throw
// sinew::Error.
void replace_file(const std::filesystem::path& file, const std::string& text,
                  const std::string& tag, const std::string& kind, const std::string& hint);

}  // namespace sinew::pages
