// The page's own files (tools/inspect/page/: the HTML skeleton, the CSS and the scripts),
// embedded at build time by cmake/FamcEmbed.cmake into a generated source.
#pragma once

#include <cstddef>
#include <string_view>

namespace famc::inspect {

struct PageAsset {
  const char* name;  // the file's name: "inspect.html", "tree.js", ...
  std::string_view text;
};

// In the order tools/CMakeLists.txt lists them (the scripts run in that order).
extern const PageAsset kPageAssets[];
extern const size_t kPageAssetCount;

}  // namespace famc::inspect
