#pragma once
/// @file capture_spec.hpp
/// @brief The scenario's `capture:` section (docs/SCENARIOS.md, "capture"): which tool captures
/// which vehicle's fixture, when the latch is commanded (or that it is automatic), and the
/// capture envelope. A pure description; the run's side: fssim/simulation/capture.hpp.
///
/// Envelope, at the capture frames (tool frame T at the tool's capture point, capture frame C
/// of the fixture; testbed.hpp): the latch succeeds when
///   |p_T - p_C| <= position,  angle(x_T, -x_C) <= angle  (about I z),
///   |v_T - v_C| <= speed      (the velocities of the two material points, in I),
/// at the latch time (a gripper: at the command and again when its jaws have closed).

#include <optional>
#include <string>

#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"

namespace fssim {

struct CaptureEnvelope {
  double position = 0.02;                ///< [m]
  double angle = 15.0 * M_PI / 180.0;    ///< [rad]
  double speed = 0.05;                   ///< [m/s]
};

struct CaptureSpec : ScenarioSectionData {
  int vehicle = -1;  ///< Testbed::vehicles index (it has a fixture)
  int tool = -1;     ///< Testbed::links index of the capturing tool
  /// Commanded latch time [s]; none: automatic (the first step inside the envelope).
  std::optional<double> at;
  CaptureEnvelope envelope;
  /// Window after the latch over which the summary's transient figures are taken [s].
  double settle = 0.5;
};

/// The section's spec, for the set of sections (fssim/sections/builtin_sections.hpp).
SectionSpec captureSection();

/// The scenario's capture, or nullptr without a `capture:` section.
const CaptureSpec* captureOf(const Scenario& s);

}  // namespace fssim
