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

/// The `<equality>` section: one inactive weld per (tool, vehicle with a fixture); empty when
/// there is none.
std::vector<std::string> weldLines(const Testbed& tb);

/// The weld's name.
std::string weldName(const Link& tool_link, const Vehicle& v);

}  // namespace fssim::detail
