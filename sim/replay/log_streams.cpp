// A lab log decoded for a replay (fssim/replay/log_streams.hpp).
#include "fssim/replay/log_streams.hpp"

#include <fmt/format.h>

#include <cmath>

#include "fssim/devices/telemetry.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "fssim/util/error.hpp"

namespace fssim::replay {

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

int indexOf(const std::vector<std::string>& names, std::string_view n) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return static_cast<int>(i);
  return -1;
}

// The host clock of each socket (a stream and link) must not go back (a clock step, not a
// reordered datagram: the kernel stamps a socket's datagrams as they arrive; a recorder reading
// several sockets may interleave them out of time order, which is fine).
void checkTime(const LogStreams& s, const lab::Record& r, int64_t record, int64_t& last) {
  if (r.t_ns < last)
    recordError(
        s, record,
        fmt::format("the {} timestamps of link {} go back by {} ms (the host clock jumped): the "
                    "replay cannot align it; cut the log there",
                    lab::toString(r.stream), r.link, static_cast<double>(last - r.t_ns) * 1e-6));
  last = r.t_ns;
}

void addCommand(LogStreams& s, const lab::Record& r, int64_t record) {
  if (r.payload.size() != 4) {
    ++s.command_bad;
    return;
  }
  const float v = devices::decodeCommand({r.payload[0], r.payload[1], r.payload[2], r.payload[3]});
  if (!std::isfinite(v)) {
    ++s.command_bad;
    return;
  }
  s.commands[static_cast<std::size_t>(r.link)].push_back({record, r.t_ns, v});
}

void addTelemetry(LogStreams& s, const lab::Record& r, int64_t record) {
  devices::Datagram d{};
  if (r.payload.size() != d.size()) {
    ++s.telemetry_bad;
    return;
  }
  std::copy(r.payload.begin(), r.payload.end(), d.begin());
  const auto t = devices::parseTelemetry(d);
  if (!t) {
    ++s.telemetry_bad;
    return;
  }
  s.telemetry[static_cast<std::size_t>(r.link)].push_back(
      {record, r.t_ns, t->position, t->velocity, t->torque});
}

// A frame's datagram: a new frame, the next part of the current one, or a repeat (dropped).
void addVicon(LogStreams& s, const lab::Record& r, int64_t record,
              const std::vector<std::string>& names) {
  const auto d = twin::decodeViconDatagram(r.payload);
  if (!d) {
    ++s.vicon_malformed;
    return;
  }
  const bool same = !s.frames.empty() && d->frame == s.frames.back().frame;
  if (!s.frames.empty() && d->frame < s.frames.back().frame) {
    ++s.vicon_frame_again;  // reordered or stale
    return;
  }
  ViconFrame* f = same ? &s.frames.back() : nullptr;
  for (const twin::ViconObject& o : d->objects) {
    const int j = indexOf(names, o.nameView());
    if (j < 0)
      recordError(s, record,
                  fmt::format("Vicon object '{}' is not the replayed testbed's (its objects: {})",
                              o.nameView(), joined(names)));
    if (f && f->objects[static_cast<std::size_t>(j)].seen) {
      ++s.vicon_frame_again;  // this frame again: a duplicate
      return;
    }
  }
  if (!f) {
    f = &s.frames.emplace_back();
    f->record = record;
    f->t_ns = r.t_ns;
    f->frame = d->frame;
    f->objects.resize(names.size());
  }
  for (const twin::ViconObject& o : d->objects) {
    ViconPose& p = f->objects[static_cast<std::size_t>(indexOf(names, o.nameView()))];
    // A pose that is not a number (a Tracker's "occluded" or a corrupt datagram) is not seen:
    // it takes no part in the lag search, the residuals or the initial pose.
    const bool finite = std::isfinite(o.trans_mm[0]) && std::isfinite(o.trans_mm[1]) &&
                        std::isfinite(o.rot_rad[2]);
    p = {finite, o.trans_mm[0] * 1e-3, o.trans_mm[1] * 1e-3, o.rot_rad[2]};
  }
}

void checkComplete(const LogStreams& s, const std::vector<std::string>& links) {
  for (std::size_t k = 0; k < links.size(); ++k)
    if (s.telemetry[k].empty())
      throw InputError(s.datagrams_file.string(), 0, "telemetry",
                       fmt::format("link {} sent no telemetry that passed its checksum: its "
                                   "initial state is unknown",
                                   links[k]));
  for (const ViconFrame& f : s.frames)
    if (f.objects[0].seen) return;
  throw InputError(s.datagrams_file.string(), 0, "vicon",
                   "no Vicon frame holds the base: its initial pose is unknown");
}

}  // namespace

[[noreturn]] void recordError(const LogStreams& s, int64_t record, const std::string& message) {
  throw InputError(s.datagrams_file.string(), static_cast<int>(record + 2),
                   fmt::format("record {}", record), message);
}

void checkLayout(const lab::LabLog& log, const std::filesystem::path& dir,
                 const std::vector<std::string>& links,
                 const std::vector<std::string>& vicon_objects) {
  const lab::LabLayout& l = log.manifest.layout;
  const std::string file = (dir / lab::kManifestFile).string();
  if (l.links != links)
    throw InputError(file, 0, "links",
                     fmt::format("the log's links ({}) are not the replayed testbed's ({}): a "
                                 "log of another testbed",
                                 joined(l.links), joined(links)));
  if (l.vicon_objects != vicon_objects)
    throw InputError(file, 0, "vicon_objects",
                     fmt::format("the log's Vicon objects ({}) are not the replayed testbed's "
                                 "({}): a log of another testbed",
                                 joined(l.vicon_objects), joined(vicon_objects)));
}

LogStreams decodeStreams(const lab::LabLog& log, const std::filesystem::path& dir) {
  LogStreams s;
  s.datagrams_file = dir / lab::kDatagramsFile;
  const auto& layout = log.manifest.layout;
  s.commands.resize(layout.links.size());
  s.telemetry.resize(layout.links.size());
  // Per stream and link (Vicon: link -1, slot 0).
  std::vector<int64_t> last(3 * (layout.links.size() + 1), INT64_MIN);
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    const lab::Record& r = log.records[i];
    const auto rec = static_cast<int64_t>(i);
    const std::size_t slot = static_cast<std::size_t>(r.stream) * (layout.links.size() + 1) +
                             static_cast<std::size_t>(r.link + 1);
    checkTime(s, r, rec, last[slot]);
    switch (r.stream) {
      case lab::Stream::Command:
        addCommand(s, r, rec);
        break;
      case lab::Stream::Telemetry:
        addTelemetry(s, r, rec);
        break;
      case lab::Stream::Vicon:
        addVicon(s, r, rec, layout.vicon_objects);
        break;
    }
  }
  checkComplete(s, layout.links);
  return s;
}

}  // namespace fssim::replay
