// The scope's page and the plotting library it uses (uPlot, from the npm
// registry at configure time, pinned by version and hash), built into the
// binary so that the browser needs no network (deploy/CMakeLists.txt).
#pragma once

#include <string_view>

namespace hilnet::scope_assets {

std::string_view page_html();
std::string_view uplot_js();
std::string_view uplot_css();

}  // namespace hilnet::scope_assets
