#include "fssim/calibrate/captures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::calib {

namespace {

constexpr double kDeg = M_PI / 180.0;

// A column found by name, with the factor that turns its values into SI.
struct Col {
  int index = -1;
  double scale = 1.0;
};

[[noreturn]] void missingColumn(const CsvTable& t, const std::string& what,
                                const std::vector<std::string>& wanted) {
  // The closest header name as a likely typo; among equally close ones, the one sharing the
  // longest prefix (q_D_degs for q_D_deg, not the valid q_A_deg).
  std::string hint;
  for (const std::string& w : wanted) {
    int best = std::max<int>(2, static_cast<int>(w.size()) / 3) + 1;
    std::size_t best_prefix = 0;
    for (const std::string& h : t.header) {
      const int d = editDistance(w, h);
      std::size_t prefix = 0;
      while (prefix < w.size() && prefix < h.size() && w[prefix] == h[prefix]) ++prefix;
      if (d < best || (d == best && prefix > best_prefix)) {
        best = d;
        best_prefix = prefix;
        hint = h;
      }
    }
    if (!hint.empty()) break;
  }
  std::string names;
  for (std::size_t i = 0; i < wanted.size(); ++i) names += fmt::format("{}'{}'", i ? " or " : "", wanted[i]);
  throw InputError(t.file, t.header_line, "", fmt::format("missing column {} ({}){}", names, what,
                                                         hint.empty() ? std::string() : fmt::format(" (did you mean '{}'?)", hint)));
}

// Column `name` (no unit conversion).
Col plainColumn(const CsvTable& t, const std::string& name, const std::string& what) {
  Col c;
  c.index = t.column(name);
  if (c.index < 0) missingColumn(t, what, {name});
  return c;
}

// An angle column: `name` in radians or `name_deg` in degrees, exactly one of them.
Col angleColumn(const CsvTable& t, const std::string& name, const std::string& what) {
  const int rad = t.column(name), deg = t.column(name + "_deg");
  if (rad >= 0 && deg >= 0)
    throw InputError(t.file, t.header_line, name,
                     fmt::format("both '{}' and '{}_deg' are given; keep one", name, name));
  if (rad < 0 && deg < 0) missingColumn(t, what, {name + "_deg", name});
  return rad >= 0 ? Col{rad, 1.0} : Col{deg, kDeg};
}

struct PoseCols {
  Col x, y, theta;
};

PoseCols poseColumns(const CsvTable& t, const std::string& stem, const std::string& what) {
  return {plainColumn(t, stem + "_x", what), plainColumn(t, stem + "_y", what),
          angleColumn(t, stem + "_theta", what)};
}

// The field of column `c` in SI, within +-limit (a finite but absurd value, e.g. -1e308,
// would overflow the residuals): otherwise InputError naming the line and the column.
double bounded(const CsvTable& t, std::size_t r, const Col& c, double limit, const char* unit) {
  const double v = t.number(r, c.index) * c.scale;
  if (!(std::abs(v) <= limit))
    throw InputError(t.file, t.lines[r], t.header[static_cast<std::size_t>(c.index)],
                     fmt::format("'{}' is out of range (at most {} {} in magnitude)",
                                 t.rows[r][static_cast<std::size_t>(c.index)], limit, unit));
  return v;
}

Pose2d readPose(const CsvTable& t, std::size_t r, const PoseCols& c) {
  return Pose2d(bounded(t, r, c.x, kMaxCapturePosition, "m"),
                bounded(t, r, c.y, kMaxCapturePosition, "m"),
                bounded(t, r, c.theta, kMaxCaptureAngle, "rad"));
}

std::vector<Col> jointColumns(const CsvTable& t, const Testbed& tb, const std::vector<int>& links,
                              const std::string& prefix) {
  std::vector<Col> cols(tb.links.size());
  for (int i : links) {
    const std::string& name = tb.links[static_cast<std::size_t>(i)].name;
    cols[static_cast<std::size_t>(i)] =
        angleColumn(t, fmt::format("{}q_{}", prefix, name), fmt::format("joint reading of link {}", name));
  }
  return cols;
}

Eigen::VectorXd readJoints(const CsvTable& t, std::size_t r, const std::vector<Col>& cols) {
  Eigen::VectorXd q =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(cols.size()),
                                std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i].index >= 0)
      q[static_cast<Eigen::Index>(i)] = bounded(t, r, cols[i], kMaxCaptureAngle, "rad");
  return q;
}

std::string num(double v) { return fmt::format("{}", v); }

}  // namespace

CaptureSet readCaptures(const CsvTable& t, const Testbed& tb, int ee_link,
                        const std::vector<int>& needed_links) {
  CaptureSet set;
  set.file = t.file;
  set.ee_name = tb.links[static_cast<std::size_t>(ee_link)].name;
  const PoseCols base = poseColumns(t, "base", "base pose");
  // End effector: generic `ee_*` columns, or the scenario's `<leaf>_*`.
  const bool generic = t.column("ee_x") >= 0;
  if (generic && t.column(set.ee_name + "_x") >= 0)
    throw InputError(t.file, t.header_line, "ee_x",
                     fmt::format("both 'ee_x' and '{}_x' are given; keep one", set.ee_name));
  const PoseCols ee = poseColumns(t, generic ? "ee" : set.ee_name, "end-effector pose");
  const std::vector<Col> qcols = jointColumns(t, tb, needed_links, "");
  const int rest = t.column("at_rest");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (rest >= 0) {
      const std::string& v = t.rows[r][static_cast<std::size_t>(rest)];
      if (v == "0" || v == "false") {
        ++set.skipped_not_at_rest;
        continue;
      }
      if (v != "1" && v != "true")
        throw InputError(t.file, t.lines[r], "at_rest", fmt::format("'{}' is not 0/1", v));
    }
    Capture c;
    c.line = t.lines[r];
    c.base = readPose(t, r, base);
    c.ee = readPose(t, r, ee);
    c.q = readJoints(t, r, qcols);
    set.captures.push_back(std::move(c));
  }
  return set;
}

ManeuverSet readManeuvers(const CsvTable& t, const Testbed& tb,
                          const std::vector<int>& needed_links) {
  ManeuverSet set;
  set.file = t.file;
  const PoseCols b0 = poseColumns(t, "before_base", "base pose before the maneuver");
  const PoseCols b1 = poseColumns(t, "after_base", "base pose after the maneuver");
  const std::vector<Col> q0 = jointColumns(t, tb, needed_links, "before_");
  const std::vector<Col> q1 = jointColumns(t, tb, needed_links, "after_");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    Maneuver m;
    m.line = t.lines[r];
    m.base_before = readPose(t, r, b0);
    m.base_after = readPose(t, r, b1);
    m.q_before = readJoints(t, r, q0);
    m.q_after = readJoints(t, r, q1);
    std::vector<std::string> moved;
    for (int i : needed_links) {
      if (std::abs(m.q_after[i] - m.q_before[i]) > kMovedThreshold) {
        moved.push_back(tb.links[static_cast<std::size_t>(i)].name);
        m.moved_link = i;
      }
    }
    if (moved.empty())
      throw InputError(t.file, m.line, "", fmt::format("no joint moved by more than {} deg",
                                                       kMovedThreshold / kDeg));
    if (moved.size() > 1) {
      std::string names;
      for (const std::string& n : moved) names += fmt::format("{}{}", names.empty() ? "" : ", ", n);
      throw InputError(t.file, m.line, "",
                       fmt::format("joints {} all moved: a maneuver moves a single joint (its "
                                   "path is then known whatever its timing)",
                                   names));
    }
    set.maneuvers.push_back(std::move(m));
  }
  return set;
}

ManeuverSet maneuversFromCaptures(const CsvTable& t, const Testbed& tb,
                                  const std::vector<int>& needed_links) {
  ManeuverSet set;
  set.file = t.file;
  const PoseCols base = poseColumns(t, "base", "base pose");
  const std::vector<Col> qcols = jointColumns(t, tb, needed_links, "");
  const int rest = t.column("at_rest");
  for (std::size_t r = 0; r + 1 < t.rows.size(); ++r) {
    if (rest >= 0)
      for (std::size_t k : {r, r + 1}) {
        const std::string& v = t.rows[k][static_cast<std::size_t>(rest)];
        if (v != "1" && v != "true")
          throw InputError(t.file, t.lines[k], "at_rest",
                           "a capture not at rest cannot start or end a maneuver");
      }
    Maneuver m;
    m.line = t.lines[r + 1];
    m.base_before = readPose(t, r, base);
    m.base_after = readPose(t, r + 1, base);
    m.q_before = readJoints(t, r, qcols);
    m.q_after = readJoints(t, r + 1, qcols);
    std::vector<std::string> moved;
    for (int i : needed_links) {
      if (std::abs(m.q_after[i] - m.q_before[i]) > kMovedThreshold) {
        moved.push_back(tb.links[static_cast<std::size_t>(i)].name);
        m.moved_link = i;
      }
    }
    if (moved.empty()) continue;
    if (moved.size() > 1) {
      std::string names;
      for (const std::string& n : moved) names += fmt::format("{}{}", names.empty() ? "" : ", ", n);
      throw InputError(t.file, m.line, "",
                       fmt::format("joints {} all moved since the capture on line {}: a maneuver "
                                   "moves a single joint",
                                   names, t.lines[r]));
    }
    set.maneuvers.push_back(std::move(m));
  }
  return set;
}

bool isManeuverTable(const CsvTable& t) {
  return t.column("before_base_x") >= 0 || t.column("after_base_x") >= 0;
}

std::string capturesCsv(const Testbed& tb, const std::vector<int>& links,
                        const std::vector<Capture>& captures) {
  std::string s = "base_x,base_y,base_theta_deg,ee_x,ee_y,ee_theta_deg";
  for (int i : links) s += fmt::format(",q_{}_deg", tb.links[static_cast<std::size_t>(i)].name);
  s += "\n";
  for (const Capture& c : captures) {
    s += fmt::format("{},{},{},{},{},{}", num(c.base[0]), num(c.base[1]), num(c.base[2] / kDeg),
                     num(c.ee[0]), num(c.ee[1]), num(c.ee[2] / kDeg));
    for (int i : links) s += fmt::format(",{}", num(c.q[i] / kDeg));
    s += "\n";
  }
  return s;
}

std::string maneuversCsv(const Testbed& tb, const std::vector<int>& links,
                         const std::vector<Maneuver>& maneuvers) {
  std::string s;
  for (const char* when : {"before_", "after_"}) {
    s += fmt::format("{}{}base_x,{}base_y,{}base_theta_deg", s.empty() ? "" : ",", when, when,
                     when);
    for (int i : links) s += fmt::format(",{}q_{}_deg", when, tb.links[static_cast<std::size_t>(i)].name);
  }
  s += "\n";
  for (const Maneuver& m : maneuvers) {
    bool first = true;
    for (const auto* pq : {&m.base_before, &m.base_after}) {
      const Pose2d& b = *pq;
      const Eigen::VectorXd& q = pq == &m.base_before ? m.q_before : m.q_after;
      s += fmt::format("{}{},{},{}", first ? "" : ",", num(b[0]), num(b[1]), num(b[2] / kDeg));
      for (int i : links) s += fmt::format(",{}", num(q[i] / kDeg));
      first = false;
    }
    s += "\n";
  }
  return s;
}

}  // namespace fssim::calib
