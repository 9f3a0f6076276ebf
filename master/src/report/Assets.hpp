#pragma once

#include <cstddef>
#include <string_view>

#include "sinew/common/Pages.hpp"

namespace sinew::master::report {

// A file built into the program (master/cmake/EmbedAssets.cmake): the
// report's page template, its Vega-Lite specs and the browser libraries.
using EmbeddedAsset = pages::EmbeddedAsset;
extern const EmbeddedAsset kEmbeddedAssets[];
extern const std::size_t kEmbeddedAssetCount;

// The asset of that name ("template", "vega", "spec/run_fitness", ...).
// Throws sinew::Error if the program has none of that name (built with
// SINEW_REPORT=OFF, or the name is wrong).
std::string_view asset(std::string_view name);

}  // namespace sinew::master::report
