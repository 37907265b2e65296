#pragma once
// The scenario's `commands:` list (internal to sim/scenario): each command read and checked
// against the testbed (links, reach, overlaps per link), turned into open-loop velocity segments
// and closed-loop position targets. Checks that need the duration (commands within the run,
// open-ended targets held to the end) wait for finish(), because a section may set the
// duration after the list is read.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "fssim/model/testbed.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/command_plan.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim::scenario_detail {

class CommandReader {
 public:
  CommandReader(const Testbed& tb, const Eigen::VectorXd& q0);

  /// Reads the `commands:` list.
  void read(const YAML::Node& list, const YamlCtx& ctx);
  /// Adds a section's segments and commands (their VelocitySegment::command counting from 0),
  /// blamed on `at` / `ctx` in messages.
  void addSection(std::vector<VelocitySegment> segs, std::vector<ScenarioCommand> cmds,
                  const YAML::Node& at, const YamlCtx& ctx);
  /// Closes open-ended targets at `duration`, checks every command lies within it and that no
  /// link takes two commands at once.
  void finish(double duration);

  /// The schedule (after finish()).
  CommandPlan plan() const;

  std::vector<ScenarioCommand> commands;
  std::vector<CaptureRequest> rest_captures;

 private:
  // Everything planned for one link: open-loop segments and targets, in list order.
  struct LinkItem {
    double t0, t1;
    bool open_end = false;  // target without an end: held until the link's next command
    int command;
    bool target = false;
    double q_target = 0.0;
    VelocitySegment seg;
    PositionTarget tgt;
  };
  // Where command k was written, and whether it is an open-ended target.
  struct Site {
    YAML::Node node;
    YamlCtx ctx;
    bool open = false;
  };

  int readLink(const YAML::Node& n, const YamlCtx& ctx) const;
  double readStart(const YAML::Node& n, const YamlCtx& ctx) const;
  std::optional<double> readEnd(const YAML::Node& n, const YamlCtx& ctx, double t0) const;
  double plannedPosition(int link, double t) const;
  void checkReach(int link, double q, const YAML::Node& at, const YamlCtx& ctx) const;
  void addSegment(int link, VelocitySegment s, int cmd);
  void record(ScenarioCommand c, const YAML::Node& n, const YamlCtx& ctx, bool open);

  void readOne(const YAML::Node& n, const YamlCtx& ctx);
  void readSingleSegment(const YAML::Node& n, const YamlCtx& ctx, ScenarioCommand& c, bool ramp);
  void readSequence(const YAML::Node& n, const YamlCtx& ctx, ScenarioCommand& c);
  void readMove(const YAML::Node& n, const YamlCtx& ctx, ScenarioCommand& c);
  VelocitySegment moveSegment(const YAML::Node& n, const YamlCtx& ctx, double t0,
                              double delta) const;
  void readTarget(const YAML::Node& n, const YamlCtx& ctx, ScenarioCommand c);

  void closeOpenTargets(double duration);
  void checkWithin(double duration) const;
  void checkOverlaps() const;

  const Testbed& tb_;
  const Eigen::VectorXd& q0_;
  std::vector<std::vector<LinkItem>> items_;
  std::vector<Site> sites_;  // one per command
  double prev_end_ = 0.0;
  bool prev_open_ = false;
};

}  // namespace fssim::scenario_detail
