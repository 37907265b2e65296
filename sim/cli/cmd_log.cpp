// `fssim log import CAPTURE --testbed TB -o DIR`: a packet capture of the lab network as a lab
// log folder (docs/LAB_LOGS.md).
#include <fmt/format.h>

#include <cstdio>

#include "cli/command.hpp"
#include "fssim/lab/lab_log.hpp"
#include "fssim/lab/pcap_import.hpp"

namespace fssim::cli {
namespace {

struct ImportArgs {
  std::string capture, testbed, output;
  lab::CaptureOptions ports;
};

// One line per stream of what the log holds and what the import skipped.
void printSummary(const lab::LabLog& log, const std::string& dir) {
  int64_t n[3] = {0, 0, 0};
  for (const auto& r : log.records) ++n[static_cast<int>(r.stream)];
  const auto& checks = log.manifest.checks;
  std::printf("%s: %lld commands, %lld telemetry, %lld Vicon datagrams of %s packets", dir.c_str(),
              static_cast<long long>(n[0]), static_cast<long long>(n[1]),
              static_cast<long long>(n[2]), checks["packets"].dump().c_str());
  std::printf("; skipped %s\n", checks["skipped"].dump().c_str());
}

std::function<int()> setupLog(CLI::App& app) {
  app.require_subcommand(1);
  auto a = std::make_shared<ImportArgs>();
  CLI::App* imp = app.add_subcommand(
      "import", "a packet capture (tcpdump -w float.pcap udp) as a lab log folder");
  imp->add_option("capture", a->capture, "pcap or pcapng file")->required();
  imp->add_option("--testbed", a->testbed, "the testbed that floated (models/*.yaml)")->required();
  imp->add_option("-o,--output", a->output, "log folder to write")->required();
  imp->add_option("--command-port", a->ports.command_port, "the links' command port")
      ->check(CLI::Range(1, 65535));
  imp->add_option("--telemetry-port", a->ports.telemetry_port,
                  "link k's telemetry goes to this port + 10 k")
      ->check(CLI::Range(1, 65535));
  imp->add_option("--vicon-port", a->ports.vicon_port, "the Vicon Tracker stream's port")
      ->check(CLI::Range(1, 65535));
  imp->add_flag("--allow-missing", a->ports.allow_missing,
                "import a capture in which testbed links sent no telemetry or testbed Vicon "
                "objects appear in no frame (listed in the manifest's checks.missing)");
  return [a] {
    checkOutputFolder(a->output, "-o");
    if (const std::string why = lab::portClash(a->ports); !why.empty())
      flagError("--vicon-port", why);
    const lab::LabLayout layout = lab::layoutOf(a->testbed);
    lab::LabLog log = lab::importCapture(a->capture, layout, a->ports);
    lab::writeLabLog(a->output, log);
    log.manifest.checks = lab::manifestJson(log.manifest, log.records)["checks"];
    printSummary(log, a->output);
    return kOk;
  };
}

const Registrar reg({"log", "lab logs of real floats: import a packet capture (LAB_LOGS.md)", 85,
                     setupLog});

}  // namespace
}  // namespace fssim::cli
