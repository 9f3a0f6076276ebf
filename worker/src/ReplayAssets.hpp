#pragma once

#include <cstddef>

#include "sinew/common/Pages.hpp"

namespace sinew::worker::replay {

// A file built into sinew-eval (master/cmake/EmbedAssets.cmake): the replay
// page's template and script, three.js and its OrbitControls addon.
using EmbeddedAsset = pages::EmbeddedAsset;
extern const EmbeddedAsset kEmbeddedAssets[];
extern const std::size_t kEmbeddedAssetCount;

}  // namespace sinew::worker::replay
