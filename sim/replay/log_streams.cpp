// A lab log decoded for a replay (fssim/replay/log_streams.hpp).
#include "fssim/replay/log_streams.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>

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

// The Vicon frames' numbering: the host period of one frame number [ns] (the median over
// consecutive frames of the arrival interval per number, increments of 1 to 10) and the offset
// added to Tracker's numbers since the last jump in them.
// A frame period below this is no Vicon rate (Tracker streams at most a few kHz) [ns].
constexpr double kMinPeriodNs = 1e4;

struct ViconNumbering {
  double period_ns = 0.0;
  int64_t offset = 0;
};

ViconNumbering viconNumbering(const lab::LabLog& log) {
  std::vector<double> per;
  int64_t f0 = -1, h0 = 0;
  for (const lab::Record& r : log.records) {
    if (r.stream != lab::Stream::Vicon) continue;
    const auto d = twin::decodeViconDatagram(r.payload);
    if (!d) continue;
    const int64_t df = static_cast<int64_t>(d->frame) - f0;
    if (f0 >= 0 && df >= 1 && df <= 10 && r.t_ns > h0)
      per.push_back(static_cast<double>(r.t_ns - h0) / static_cast<double>(df));
    f0 = d->frame;
    h0 = r.t_ns;
  }
  ViconNumbering n;
  if (per.empty()) return n;
  std::nth_element(per.begin(), per.begin() + static_cast<std::ptrdiff_t>(per.size() / 2),
                   per.end());
  n.period_ns = per[per.size() / 2];
  if (n.period_ns < kMinPeriodNs) n.period_ns = 0.0;  // not a frame rate: no re-basing
  return n;
}

// Whether frame number df ahead of a frame (negative: behind) arriving dh [ns] after it agrees
// with the arrivals: not ahead of them by more than tol frames, not behind by more than tol.
bool agrees(const ViconNumbering& num, int64_t df, int64_t dh, double tol) {
  const double by_time = static_cast<double>(dh) / num.period_ns;
  return static_cast<double>(df) <= by_time + tol && static_cast<double>(df) >= -tol;
}

// Whether the next kViconConfirmFrames Vicon frames after record i (other numbers than `frame`:
// not its other parts) agree with frame `frame` arriving at h: a numbering they continue.
bool confirmed(const lab::LabLog& log, std::size_t i, uint32_t frame, int64_t h,
               const ViconNumbering& num, double tol) {
  int seen = 0;
  for (std::size_t j = i + 1; j < log.records.size() && seen < kViconConfirmFrames; ++j) {
    const lab::Record& r = log.records[j];
    if (r.stream != lab::Stream::Vicon) continue;
    const auto d = twin::decodeViconDatagram(r.payload);
    if (!d || d->frame == frame) continue;
    const int64_t df = static_cast<int64_t>(d->frame) - static_cast<int64_t>(frame);
    if (!agrees(num, df, r.t_ns - h, tol)) return false;
    ++seen;
  }
  return seen > 0;
}

// The index of the frame of record i, numbered `frame`, arriving at h: Tracker's number plus the
// offset, unless the number jumps against the arrivals (ahead of what they say by more than
// kViconNumberJumpS, or back by more than that). Then, when the next frames confirm the new
// numbering (a renumbered stream), the count continues from the previous frame by its arrival
// interval (a gap, as a lost telemetry tick is); when they do not (a stale or corrupt number),
// none: the datagram is dropped.
std::optional<int64_t> frameIndex(LogStreams& s, ViconNumbering& num, const lab::LabLog& log,
                                  std::size_t i, uint32_t frame, int64_t h) {
  const int64_t idx = static_cast<int64_t>(frame) + num.offset;
  if (s.frames.empty() || num.period_ns <= 0.0) return idx;
  const ViconFrame& prev = s.frames.back();
  const double tol = kViconNumberJumpS * 1e9 / num.period_ns;
  if (agrees(num, idx - prev.index, h - prev.t_ns, tol)) return idx;
  if (!confirmed(log, i, frame, h, num, tol)) return std::nullopt;
  // h >= prev.t_ns (checkTime) and period_ns >= kMinPeriodNs: by_time < 1e15, clamped anyway.
  const double by_time = std::clamp(static_cast<double>(h - prev.t_ns) / num.period_ns, 0.0, 1e15);
  const int64_t fixed = prev.index + std::max<int64_t>(1, std::llround(by_time));
  num.offset += fixed - idx;
  ++s.vicon_renumbered;
  return fixed;
}

// A frame's datagram: a new frame, the next part of the current one, or a repeat (dropped).
void addVicon(LogStreams& s, const lab::LabLog& log, std::size_t i,
              const std::vector<std::string>& names, ViconNumbering& num) {
  const lab::Record& r = log.records[i];
  const auto record = static_cast<int64_t>(i);
  const auto d = twin::decodeViconDatagram(r.payload);
  if (!d) {
    ++s.vicon_malformed;
    return;
  }
  const std::optional<int64_t> at = frameIndex(s, num, log, i, d->frame, r.t_ns);
  const int64_t idx = at.value_or(-1);
  const bool same = !s.frames.empty() && idx == s.frames.back().index;
  if (!at || (!s.frames.empty() && idx < s.frames.back().index)) {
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
    f->index = idx;
    f->objects.resize(names.size());
  }
  for (const twin::ViconObject& o : d->objects) {
    ViconPose& p = f->objects[static_cast<std::size_t>(indexOf(names, o.nameView()))];
    // A pose that is not a number (a Tracker's "occluded" or a corrupt datagram) is not seen:
    // it takes no part in the lag search, the residuals or the initial pose.
    const bool finite =
        std::isfinite(o.trans_mm[0]) && std::isfinite(o.trans_mm[1]) && std::isfinite(o.rot_rad[2]);
    p = {finite, o.trans_mm[0] * 1e-3, o.trans_mm[1] * 1e-3, o.rot_rad[2]};
  }
}

// A link's side of a row: where its telemetry came from, where a command went.
const twin::Endpoint& linkSide(const lab::Record& r) {
  return r.stream == lab::Stream::Telemetry ? r.src : r.dst;
}

// The `link` column against the addresses: every link is its own host (TWIN.md, "Addresses and
// ports"; `fssim log import` refuses two links sending from one endpoint, the Python lab client
// does not check it), so the rows of one link-side endpoint are one link's. A row labelled
// otherwise than most of its endpoint's rows is a relabelled row: refused (it would be compared as
// another link's).
void checkLinkLabels(const LogStreams& s, const lab::LabLog& log) {
  std::map<std::pair<std::string, int>, std::vector<int64_t>> rows;  // endpoint -> per link
  const std::size_t nl = log.manifest.layout.links.size();
  for (const lab::Record& r : log.records) {
    if (r.stream == lab::Stream::Vicon) continue;
    auto& n = rows[{linkSide(r).addr.str(), linkSide(r).port}];
    n.resize(nl, 0);
    ++n[static_cast<std::size_t>(r.link)];
  }
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    const lab::Record& r = log.records[i];
    if (r.stream == lab::Stream::Vicon) continue;
    const auto& n = rows[{linkSide(r).addr.str(), linkSide(r).port}];
    const auto most = static_cast<std::size_t>(std::max_element(n.begin(), n.end()) - n.begin());
    if (most == static_cast<std::size_t>(r.link)) continue;
    const auto& names = log.manifest.layout.links;
    recordError(s, static_cast<int64_t>(i),
                fmt::format("its link column says link {} ({}), but {} ({} of this {}) is link "
                            "{}'s ({}) in {} of its {} rows: a relabelled row",
                            r.link, names[static_cast<std::size_t>(r.link)], linkSide(r).str(),
                            r.stream == lab::Stream::Telemetry ? "the source" : "the destination",
                            lab::toString(r.stream), most, names[most], n[most],
                            std::accumulate(n.begin(), n.end(), int64_t{0})));
  }
}

// An exact copy of the previous datagram of its socket (the same bytes and addresses) within
// kDuplicateNs of it: the network (a mirrored switch port, a capture on two interfaces)
// delivered it twice.
bool exactCopy(const lab::Record& r, const lab::Record* prev) {
  return prev && r.t_ns - prev->t_ns <= kDuplicateNs && r.payload == prev->payload &&
         r.src == prev->src && r.dst == prev->dst;
}

// Per stream and link (Vicon: link -1, slot 0), a socket's slot.
std::size_t slotOf(const lab::Record& r, std::size_t links) {
  return static_cast<std::size_t>(r.stream) * (links + 1) + static_cast<std::size_t>(r.link + 1);
}

// Per record, whether it is an exact copy (exactCopy) to drop: telemetry and Vicon always;
// commands only in a mirrored log (kMirroredShare of the telemetry and Vicon datagrams are
// copies), since a ground station that sends one command twice back to back is fed twice.
std::vector<uint8_t> copiesToDrop(const lab::LabLog& log, std::size_t links) {
  std::vector<const lab::Record*> kept(3 * (links + 1), nullptr);
  std::vector<uint8_t> copy(log.records.size(), 0);
  std::size_t others = 0, other_copies = 0;
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    const lab::Record& r = log.records[i];
    const std::size_t slot = slotOf(r, links);
    copy[i] = exactCopy(r, kept[slot]) ? 1 : 0;
    if (!copy[i]) kept[slot] = &r;
    if (r.stream == lab::Stream::Command) continue;
    ++others;
    other_copies += copy[i];
  }
  const bool mirrored =
      other_copies > 0 && static_cast<double>(other_copies) >= kMirroredShare * others;
  for (std::size_t i = 0; i < log.records.size(); ++i)
    if (!mirrored && log.records[i].stream == lab::Stream::Command) copy[i] = 0;
  return copy;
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
  checkLinkLabels(s, log);
  // Per socket (slotOf): the last timestamp.
  std::vector<int64_t> last(3 * (layout.links.size() + 1), INT64_MIN);
  const std::vector<uint8_t> copy = copiesToDrop(log, layout.links.size());
  ViconNumbering num = viconNumbering(log);
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    const lab::Record& r = log.records[i];
    const auto rec = static_cast<int64_t>(i);
    checkTime(s, r, rec, last[slotOf(r, layout.links.size())]);
    if (copy[i]) {
      ++s.duplicates;
      continue;
    }
    switch (r.stream) {
      case lab::Stream::Command:
        addCommand(s, r, rec);
        break;
      case lab::Stream::Telemetry:
        addTelemetry(s, r, rec);
        break;
      case lab::Stream::Vicon:
        addVicon(s, log, i, layout.vicon_objects, num);
        break;
    }
  }
  checkComplete(s, layout.links);
  return s;
}

}  // namespace fssim::replay
