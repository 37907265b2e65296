#pragma once
/// @file page.hpp
/// @brief The self-contained viewer page of a run: viewer/index.html with the JavaScript
/// libraries (three.js and OrbitControls from Debian's libjs-three, dygraphs from libjs-dygraphs),
/// the viewer's own scripts and styles (viewer/) and the run's data inlined, so it opens from disk.
///
/// The data (docs/VIEWER.md, "Data format") is one JSON object: `format` ("fssim-view/1"),
/// `summary` (summary.json), `viewer` (versions), `notices`, `scene` (scene.hpp), `frames`
/// (animation poses), `plots` (plots.hpp); a live page has `live` instead of frames and plots
/// (live_server.hpp). Numeric arrays are base64 strings of little-endian float64 (times) or
/// float32 (values). The same run folder gives the same bytes.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fssim/view/run_folder.hpp"

namespace fssim::view {

/// Budgets for long runs (docs/VIEWER.md, "Long runs").
struct ViewOptions {
  int max_frames = 12000;          ///< animation frames (every k-th state row, k = frameStride)
  int max_plot_rows = 4000;        ///< rows per plot (min/max thinning, plots.hpp)
  std::string ghost = "analytic";  ///< which prediction of the compare output is the ghost
};

/// What went into a page.
struct ViewStats {
  std::vector<std::string> notices;
  int state_rows = 0;
  int frames = 0;
  int frame_stride = 1;
  int plots = 0;
  bool ghost = false;
  std::size_t data_bytes = 0;  ///< the embedded JSON
  std::size_t page_bytes = 0;
};

/// The page's data object for `run`. A state.csv that cannot be shown (malformed, truncated, time
/// going backwards, a non-unit quaternion, not the model's joints) is an fssim::InputError naming
/// the file, line and column: bad input, no page. A malformed telemetry.csv or compare output
/// only leaves its plots (and the ghost) out, with a notice saying why.
nlohmann::ordered_json viewData(const RunFolder& run, const ViewOptions& opt, ViewStats* stats);

/// The libraries and templates the page inlines: the Debian packages' files (paths fixed when
/// fssim is configured) and the viewer's own files, `viewer/` of the data folders
/// (fssim/util/data_paths.hpp: the data folders, then the current folder). Throws
/// std::runtime_error naming a missing library file and its package, fssim::InputError naming a
/// missing viewer/ file and the folders looked at.
struct PageAssets {
  std::string html;                 ///< viewer/index.html
  std::string css;                  ///< viewer/viewer.css + dygraph.css
  std::string libs;                 ///< three.min.js, OrbitControls.js, dygraph.min.js
  std::string app;                  ///< the viewer's scripts, in load order
  nlohmann::ordered_json versions;  ///< library versions, for the summary
};
PageAssets loadPageAssets();

/// The HTML page: `assets` with `data` inlined (every '<' in the JSON escaped so that no text of
/// the run can end the script element).
std::string renderPage(const nlohmann::ordered_json& data, const PageAssets& assets);

/// viewData + renderPage; fills `stats` (page_bytes included).
std::string buildPage(const RunFolder& run, const ViewOptions& opt, const PageAssets& assets,
                      ViewStats* stats);

}  // namespace fssim::view
