// The viewer page: templates and libraries inlined with the run's data (page.hpp).
#include "fssim/view/page.hpp"

#include <filesystem>
#include <stdexcept>

#include "fssim/model/names.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/data_paths.hpp"

namespace fssim::view {

namespace {

namespace fs = std::filesystem;

struct Asset {
  const char* path;
  const char* package;  ///< what installs it
};

// Paths fixed at configure time (CMakeLists.txt finds them and names the packages).
const Asset kThree{FSSIM_THREE_JS, "libjs-three"};
const Asset kOrbit{FSSIM_ORBIT_JS, "libjs-three"};
const Asset kDygraph{FSSIM_DYGRAPH_JS, "libjs-dygraphs"};
const Asset kDygraphCss{FSSIM_DYGRAPH_CSS, "libjs-dygraphs"};
// The viewer's scripts in load order: data source, checks, 3-D, plots, live feed, page.
const char* kAppScripts[] = {"data_source.js", "validate.js", "scene3d.js",
                             "plots.js",       "live.js",     "app.js"};

std::string read(const Asset& a) {
  if (!fs::is_regular_file(a.path))
    throw std::runtime_error(std::string(a.path) + " not found: install the Debian package " +
                             a.package + " (scripts/install-deps.sh)");
  return readFile(a.path);
}

// The viewer's own files, shipped in viewer/ beside models/ and scenarios/: looked up as every
// shipped file is (data_paths.hpp: the data folders, then the current folder). Missing: bad
// input (exit 2), naming where it looked.
std::string viewerFile(const char* name) {
  const fs::path rel = fs::path("viewer") / name;
  const fs::path found = shippedFile(rel);
  if (fs::is_regular_file(found)) return readFile(found);
  std::string looked;
  for (const fs::path& d : dataDirs()) looked += (d / rel).string() + ", ";
  looked += (fs::current_path() / rel).string();
  throw InputError(rel.string(), 0, "",
                   "not found (looked in " + looked +
                       "): run fssim from the source tree or an install, or set FSSIM_DATA_DIR "
                       "to the folder holding viewer/");
}

// Replaces the one occurrence of `marker` in `s`.
void fill(std::string* s, const std::string& marker, const std::string& text) {
  const auto at = s->find(marker);
  if (at == std::string::npos || s->find(marker, at + 1) != std::string::npos)
    throw std::runtime_error("viewer/index.html must hold " + marker + " exactly once");
  s->replace(at, marker.size(), text);
}

// XML's escapes (fssim/model/names.hpp), and '@' as &#64;: no page marker can come from the
// run's text.
std::string htmlEscape(const std::string& s) {
  std::string out;
  for (const char ch : xmlEscape(s)) {
    if (ch == '@')
      out += "&#64;";
    else
      out += ch;
  }
  return out;
}

// JSON safe inside <script>: every '<' (only ever inside strings) as \u003c.
std::string scriptSafeJson(const nlohmann::ordered_json& data) {
  const std::string j = data.dump();
  std::string out;
  out.reserve(j.size());
  for (char ch : j) {
    if (ch == '<')
      out += "\\u003c";
    else
      out += ch;
  }
  return out;
}

}  // namespace

PageAssets loadPageAssets() {
  PageAssets a;
  a.html = viewerFile("index.html");
  a.css = read(kDygraphCss) + "\n" + viewerFile("viewer.css");
  a.libs = read(kThree) + "\n;\n" + read(kOrbit) + "\n;\n" + read(kDygraph) + "\n";
  for (const char* s : kAppScripts) a.app += viewerFile(s) + "\n";
  a.versions = {{"three.js", FSSIM_THREE_VERSION}, {"dygraphs", FSSIM_DYGRAPH_VERSION}};
  return a;
}

namespace {

std::string pageWith(const std::string& json, const std::string& title, const PageAssets& a) {
  std::string page = a.html;
  // Data last: the run's text is never searched for markers.
  fill(&page, "@FSSIM_TITLE@", htmlEscape(title));
  fill(&page, "/*@FSSIM_CSS@*/", a.css);
  fill(&page, "/*@FSSIM_LIBS@*/", a.libs);
  fill(&page, "/*@FSSIM_APP@*/", a.app);
  fill(&page, "@FSSIM_DATA@", json);
  return page;
}

std::string titleOf(const nlohmann::ordered_json& data) {
  if (data.contains("summary") && data["summary"].contains("scenario") &&
      data["summary"]["scenario"].is_string())
    return data["summary"]["scenario"].get<std::string>();
  return "run";
}

}  // namespace

std::string renderPage(const nlohmann::ordered_json& data, const PageAssets& a) {
  return pageWith(scriptSafeJson(data), titleOf(data), a);
}

std::string buildPage(const RunFolder& run, const ViewOptions& opt, const PageAssets& assets,
                      ViewStats* stats) {
  nlohmann::ordered_json data = viewData(run, opt, stats);
  for (const auto& [k, v] : assets.versions.items()) data["viewer"][k] = v;
  const std::string json = scriptSafeJson(data);
  stats->data_bytes = json.size();
  std::string page = pageWith(json, titleOf(data), assets);
  stats->page_bytes = page.size();
  return page;
}

}  // namespace fssim::view
