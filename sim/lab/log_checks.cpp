// The checks of a lab log's datagrams (fssim/lab/log_checks.hpp).
#include "fssim/lab/log_checks.hpp"

#include <algorithm>
#include <cstring>

#include "fssim/devices/telemetry.hpp"
#include "fssim/twin/vicon_stream.hpp"

namespace fssim::lab {
namespace {

using Json = nlohmann::ordered_json;

struct LinkCounts {
  int64_t telemetry = 0, telemetry_bad_size = 0, telemetry_bad_checksum = 0;
  int64_t commands = 0, command_bad_size = 0;
};

struct ViconCounts {
  int64_t datagrams = 0, malformed = 0, frame_repeated = 0, frame_back = 0, frames_skipped = 0;
  int64_t foreign_objects = 0;
  bool any = false;
  uint32_t prev = 0, max = 0;  ///< the previous datagram's frame, the largest so far
};

void countTelemetry(const Record& r, LinkCounts& c) {
  ++c.telemetry;
  if (r.payload.size() != devices::Datagram{}.size()) {
    ++c.telemetry_bad_size;
    return;
  }
  devices::Datagram d{};
  std::memcpy(d.data(), r.payload.data(), d.size());
  if (!devices::parseTelemetry(d)) ++c.telemetry_bad_checksum;
}

void countVicon(const Record& r, const LabLayout& layout, ViconCounts& c) {
  ++c.datagrams;
  const auto v = twin::decodeViconDatagram(r.payload);
  if (!v) {
    ++c.malformed;
    return;
  }
  c.foreign_objects += static_cast<int64_t>(foreignViconNames(r.payload, layout).size());
  if (c.any) {
    if (v->frame == c.prev)
      ++c.frame_repeated;
    else if (v->frame < c.max)
      ++c.frame_back;
    if (v->frame > c.max + 1) c.frames_skipped += v->frame - c.max - 1;
  }
  c.max = c.any ? std::max(c.max, v->frame) : v->frame;
  c.prev = v->frame;
  c.any = true;
}

}  // namespace

std::vector<std::string> foreignViconNames(std::span<const uint8_t> payload,
                                           const LabLayout& layout) {
  std::vector<std::string> out;
  const auto v = twin::decodeViconDatagram(payload);
  if (!v) return out;
  for (const auto& o : v->objects) {
    const std::string name(o.nameView());
    if (std::find(layout.vicon_objects.begin(), layout.vicon_objects.end(), name) ==
        layout.vicon_objects.end())
      out.push_back(name);
  }
  return out;
}

Json checksOf(const std::vector<Record>& records, const LabLayout& layout) {
  std::vector<LinkCounts> links(layout.links.size());
  ViconCounts vicon;
  int64_t last_t[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  int64_t backwards[3] = {0, 0, 0};
  for (const Record& r : records) {
    const int s = static_cast<int>(r.stream);
    if (r.t_ns < last_t[s]) ++backwards[s];
    last_t[s] = std::max(last_t[s], r.t_ns);
    if (r.stream == Stream::Vicon) {
      countVicon(r, layout, vicon);
      continue;
    }
    if (r.link < 0 || r.link >= static_cast<int>(links.size())) continue;  // readers refuse it
    LinkCounts& c = links[static_cast<std::size_t>(r.link)];
    if (r.stream == Stream::Telemetry) {
      countTelemetry(r, c);
    } else {
      ++c.commands;
      if (r.payload.size() != 4) ++c.command_bad_size;
    }
  }
  Json j;
  j["links"] = Json::object();
  for (std::size_t k = 0; k < links.size(); ++k) {
    const LinkCounts& c = links[k];
    j["links"][layout.links[k]] = {{"commands", c.commands},
                                   {"command_bad_size", c.command_bad_size},
                                   {"telemetry", c.telemetry},
                                   {"telemetry_bad_size", c.telemetry_bad_size},
                                   {"telemetry_bad_checksum", c.telemetry_bad_checksum}};
  }
  j["vicon"] = {
      {"datagrams", vicon.datagrams},           {"malformed", vicon.malformed},
      {"frame_repeated", vicon.frame_repeated}, {"frame_back", vicon.frame_back},
      {"frames_skipped", vicon.frames_skipped}, {"foreign_objects", vicon.foreign_objects}};
  j["time_backwards"] = {
      {"command", backwards[0]}, {"telemetry", backwards[1]}, {"vicon", backwards[2]}};
  return j;
}

}  // namespace fssim::lab
