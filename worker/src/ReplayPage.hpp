#pragma once

// sinew-eval's outputs of a recorded evaluation (docs/report.md, "Replay"):
// the replay page, one self-contained HTML file that draws the recording in
// 3D with three.js, and the recording as JSON, which `sinew report` reads
// for the champion's gait plots.

#include <filesystem>
#include <string>

#include "sinew/v1/replay.pb.h"

namespace sinew::worker::replay {

// The page: web/replay/template.html with three.js, OrbitControls, the
// page's script and the recording inlined. Throws sinew::Error if sinew-eval
// was built without the page (SINEW_REPORT=OFF).
std::string page(const v1::Recording& recording);

// The recording as JSON (protobuf's mapping, proto field names).
std::string json(const v1::Recording& recording);

// Writes `text` to `file` atomically. An existing file is replaced only if
// its start holds `tag` (a file this program wrote): otherwise a
// ConfigError naming it, so a mistyped path costs nothing.
void write_file(const std::filesystem::path& file, const std::string& text, const std::string& tag);

// The tags write_file looks for in an existing page and recording.
inline constexpr const char* kPageTag = "<meta name=\"generator\" content=\"sinew-eval replay\">";
inline constexpr const char* kRecordingTag = "\"format\": \"sinew recording 1\"";

}  // namespace sinew::worker::replay
