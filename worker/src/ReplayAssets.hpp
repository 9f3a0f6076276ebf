#pragma once

#include <cstddef>

namespace sinew::worker::replay {

// A file built into sinew-eval (master/cmake/EmbedAssets.cmake): the replay
// page's template and script, three.js and its OrbitControls addon.
struct EmbeddedAsset {
  const char* name;
  const char* begin;
  const char* end;
};
extern const EmbeddedAsset kEmbeddedAssets[];
extern const std::size_t kEmbeddedAssetCount;

}  // namespace sinew::worker::replay
