#include "fssim/devices/table_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fssim::devices {

namespace {

constexpr double kMicro = 1e-6;
constexpr const char* kFormat = "fssim-table-map";
constexpr int kVersion = 1;

// "x<i>y<j>" -> (i, j); false when the key is not of that form.
bool parseTermKey(const std::string& k, int& i, int& j) {
  if (k.size() < 4 || k[0] != 'x') return false;
  const std::size_t y = k.find('y');
  if (y == std::string::npos || y < 2 || y + 1 >= k.size()) return false;
  const std::string a = k.substr(1, y - 1), b = k.substr(y + 1);
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 2 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(a) || !digits(b)) return false;
  i = std::stoi(a);
  j = std::stoi(b);
  return true;
}

// u^0..u^d for d = kMaxTableDegree, on the stack.
void powers(double u, double (&p)[kMaxTableDegree + 1]) {
  p[0] = 1.0;
  for (int k = 1; k <= kMaxTableDegree; ++k) p[k] = p[k - 1] * u;
}

}  // namespace

bool TableField::any() const {
  return std::any_of(terms.begin(), terms.end(),
                     [](const TableTerm& t) { return t.i + t.j >= 1 && t.c != 0.0; });
}

int TableField::degree() const {
  int d = 0;
  for (const TableTerm& t : terms) d = std::max(d, t.i + t.j);
  return d;
}

double TableField::height(double x, double y) const {
  double pu[kMaxTableDegree + 1], pv[kMaxTableDegree + 1];
  powers((x - origin.x()) / scale, pu);
  powers((y - origin.y()) / scale, pv);
  double z = 0.0;
  for (const TableTerm& t : terms) z += t.c * pu[t.i] * pv[t.j];
  return z;
}

Eigen::Vector2d TableField::gradient(double x, double y) const {
  double pu[kMaxTableDegree + 1], pv[kMaxTableDegree + 1];
  powers((x - origin.x()) / scale, pu);
  powers((y - origin.y()) / scale, pv);
  double gx = 0.0, gy = 0.0;
  for (const TableTerm& t : terms) {
    if (t.i > 0) gx += t.c * t.i * pu[t.i - 1] * pv[t.j];
    if (t.j > 0) gy += t.c * t.j * pu[t.i] * pv[t.j - 1];
  }
  return Eigen::Vector2d(gx, gy) / scale;
}

TableField parseTableMap(const YAML::Node& root, const YamlCtx& ctx) {
  checkMap(root, ctx, {"format", "version", "origin", "scale", "terms"},
           {"format", "version", "terms"});
  if (readString(root["format"], ctx / "format") != kFormat)
    (ctx / "format").fail(root["format"], fmt::format("must be '{}'", kFormat));
  const int version = readInt(root["version"], ctx / "version");
  if (version != kVersion)
    (ctx / "version").fail(root["version"],
                           fmt::format("version {} is not readable here (this fssim reads {})",
                                       version, kVersion));
  TableField f;
  f.file = ctx.file;
  if (root["origin"]) f.origin = readVector(root["origin"], ctx / "origin", 2);
  if (root["scale"]) f.scale = readPositive(root["scale"], ctx / "scale");
  const YAML::Node terms = root["terms"];
  const YamlCtx ct = ctx / "terms";
  if (!terms.IsMap()) ct.fail(terms, "must be a map x<i>y<j>: coefficient [um]");
  for (const auto& kv : terms) {
    const std::string key = readKey(kv.first, ct);
    TableTerm t;
    if (!parseTermKey(key, t.i, t.j))
      (ct / key).fail(kv.first, "a term is written x<i>y<j> (e.g. x2y0 for u^2)");
    if (t.i + t.j > kMaxTableDegree)
      (ct / key).fail(kv.first, fmt::format("degree {} above the highest, {}", t.i + t.j,
                                            kMaxTableDegree));
    for (const TableTerm& o : f.terms)
      if (o.i == t.i && o.j == t.j) (ct / key).fail(kv.first, "the same term twice");
    const double c_um = readDouble(kv.second, ct / key);
    if (std::abs(c_um) > 1e5)  // 0.1 m: no granite table is that far from flat
      (ct / key).fail(kv.second, fmt::format("{} um is beyond 1e5 um (0.1 m)", c_um));
    t.c = c_um * kMicro;
    f.terms.push_back(t);
  }
  return f;
}

TableField loadTableMap(const std::string& path) {
  YamlCtx ctx;
  ctx.file = path;
  return parseTableMap(loadYamlFile(path), ctx);
}

std::string formatTableMap(const TableField& f, const std::vector<std::string>& header) {
  std::ostringstream o;
  for (const std::string& h : header) o << "# " << h << "\n";
  o << "format: " << kFormat << "\nversion: " << kVersion << "\n";
  o << fmt::format("origin: [{}, {}]   # (x0, y0) [m] in I\n", f.origin.x(), f.origin.y());
  o << fmt::format("scale: {}   # L [m]: u = (x - x0) / L, v = (y - y0) / L\n", f.scale);
  o << "terms:   # z [um] = sum c u^i v^j, key x<i>y<j>\n";
  std::vector<TableTerm> t = f.terms;
  std::stable_sort(t.begin(), t.end(), [](const TableTerm& a, const TableTerm& b) {
    return a.i + a.j != b.i + b.j ? a.i + a.j < b.i + b.j : a.i > b.i;
  });
  if (t.empty()) o << "  {}\n";
  for (const TableTerm& k : t) o << fmt::format("  x{}y{}: {}\n", k.i, k.j, k.c / kMicro);
  return o.str();
}

TableField tiltPlane(double angle, double direction) {
  TableField f;
  const double s = std::sin(angle);
  f.terms = {{1, 0, -s * std::cos(direction)}, {0, 1, -s * std::sin(direction)}};
  return f;
}

}  // namespace fssim::devices
