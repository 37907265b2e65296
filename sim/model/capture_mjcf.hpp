#pragma once
// MJCF lines of the capture interfaces (sim/model/mjcf.cpp writes them): a leaf link's tool, a
// vehicle's fixture, the contact attributes of every capture geom and the inactive weld of
// each tool and fixture. Names: geoms `<link>_tool*`, site `<link>_tool` (the tool's capture
// point, frame T = L's axes); geoms `<vehicle>_fixture*`, site `<vehicle>_capture` (frame C);
// weld `capture_<link>_<vehicle>` (body1 the tool's link, body2 the vehicle; anchor the
// capture point in V; relpose written at the latch, fssim/simulation/capture.hpp).

#include <string>
#include <vector>

#include "fssim/model/testbed.hpp"

namespace fssim::detail {

/// The contact attributes of a capture geom. Servicer geoms (tools, arm links: contype 2,
/// conaffinity 4) touch target geoms (hulls, fixtures: contype 4, conaffinity 2) only: no
/// contact within the servicer, between vehicles, or with the table (contype 1).
std::string captureContactAttrs(const ContactParams& c, bool servicer);

/// The tool geoms and site of leaf link `L`, in L (empty without a tool).
std::vector<std::string> toolLines(const Link& L, const ContactParams& c);

/// The tool's capture point in L [m]: probe, its tip (a + length, 0, 0); gripper, the middle of
/// its jaws (a + length / 2, 0, 0).
Eigen::Vector3d toolPoint(const Link& L);

/// The fixture geoms and the capture-frame site of vehicle `v`, in V (empty without one).
std::vector<std::string> fixtureLines(const Vehicle& v, const ContactParams& c);

/// The capture contact's solref: (timeconst / zeta, zeta), zeta = ContactParams::dampratio(), so
/// that MuJoCo's stiffness 1 / (dmax solref0 zeta)^2 = 1 / (dmax timeconst)^2 does not grow with
/// the restitution ((timeconst, zeta) would make omega 1 / zeta times higher: for e = 0.9 a 4 ms
/// period at the 1 ms step, which RK4 does not resolve).
/// The latch's weld as a soft constraint (MuJoCo's solref = (kWeldTimeconst, 1), solimp =
/// (kWeldImpedance, kWeldImpedance, 0.001)): its rows' acceleration follows
/// a = d a_ref + (1 - d) a_free, a_ref = -b v - k r, b = 2 / (d tc), k = 1 / (d tc)^2, so the
/// target is rigid on the tool's link up to the leak (1 - d) of the free relative acceleration
/// and a lag of about tc. MuJoCo's defaults (0.02 s, 0.95) let 5% leak: the post-latch twists then
/// missed the rigid-leaf prediction by 2e-4 relative; these give < 1e-6 (capture_test.cpp). tc is
/// twice the shipped 1 ms step, MuJoCo's stated lower limit for a stable constraint.
inline constexpr double kWeldTimeconst = 0.002;  ///< [s]
inline constexpr double kWeldImpedance = 0.9999;  ///< MuJoCo's largest solimp d
/// The `<equality>` section: one inactive weld per (tool, vehicle with a fixture); empty when
/// there is none.
std::vector<std::string> weldLines(const Testbed& tb);

/// The weld's name.
std::string weldName(const Link& tool_link, const Vehicle& v);

}  // namespace fssim::detail
