#pragma once
/// @file table_map.hpp
/// @brief The height of the granite over the table plane, z(x, y), as a low-order 2-D
/// polynomial, and its file format (a table map, named by a scenario's `devices: {table_map:}`).
///
/// ```
/// z(x, y) = sum_k c_k u^i_k v^j_k      u = (x - x0) / L,  v = (y - y0) / L      [m]
/// grad z  = (dz/dx, dz/dy) = sum_k c_k (i u^(i-1) v^j, j u^i v^(j-1)) / L         [m/m]
/// ```
/// (x, y) in the table frame I [m]; (x0, y0) = `origin`, L = `scale` [m]. A pad that carries the
/// weight share m_k rides on the surface and feels the horizontal force -m_k g grad z at its
/// position (the small-slope limit: |grad z| is below 1e-3 on any real table, so the normal's
/// tilt is its gradient to 1e-6 relative). A plane z = -sin(angle) (cos dir x + sin dir y) is the
/// table tilt of `devices: {table_tilt:}` (docs/DEVICES.md, "Table height field").
///
/// File (YAML, strict: unknown keys, non-numbers, degrees beyond kMaxDegree are InputError at the
/// file, line and key):
/// ```yaml
/// format: fssim-table-map
/// version: 1
/// origin: [0.0, 0.0]     # (x0, y0) [m] in I
/// scale: 2.0             # L [m]
/// terms:                 # c of u^i v^j, written x<i>y<j>, in micrometres
///   x1y0: -40.0
///   x2y0: 15.0
///   x0y2: 15.0
/// ```

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"

namespace fssim::devices {

/// One term c u^i v^j of the height polynomial.
struct TableTerm {
  int i = 0, j = 0;
  double c = 0.0;  ///< [m]
};

/// The highest total degree i + j a table map may hold.
constexpr int kMaxTableDegree = 6;

struct TableField {
  std::string file;                          ///< where it was read from ("" when built in code)
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< (x0, y0) [m] in I
  double scale = 1.0;                        ///< L [m]
  std::vector<TableTerm> terms;              ///< at most one per (i, j)

  /// True when some term of degree >= 1 is not zero (the constant does not push).
  bool any() const;
  /// Highest total degree i + j among the terms (0 when none).
  int degree() const;
  /// z(x, y) [m].
  double height(double x, double y) const;
  /// grad z at (x, y) [m/m]. No allocation.
  Eigen::Vector2d gradient(double x, double y) const;
};

/// Reads a table map file (format above). Errors: InputError at the file, line and key.
TableField loadTableMap(const std::string& path);
/// Parses a table map document; `ctx.file` names it in messages.
TableField parseTableMap(const YAML::Node& root, const YamlCtx& ctx);
/// The file text of `f` (numbers shortest round-trip; terms in (degree, i descending) order);
/// `header` lines are written first as comments. parseTableMap(formatTableMap(f)) gives f's
/// coefficients to round-off (they are written in um).
std::string formatTableMap(const TableField& f, const std::vector<std::string>& header = {});

/// The plane of a table tilt: z = -sin(angle) (cos(direction) x + sin(direction) y), whose force
/// -m g grad z is the tilt's m g sin(angle) (cos dir, sin dir) (angle, direction [rad]).
TableField tiltPlane(double angle, double direction);

}  // namespace fssim::devices
