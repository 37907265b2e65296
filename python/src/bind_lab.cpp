// The lab side (fssim.lab, docs/LAB_LOGS.md): the link and Vicon codecs of the C++ (never
// re-implemented in Python), the testbed's log layout, and the lab log folder's writer and
// reader. The Python client (python/fssim/lab.py) does the sockets.

#include <sys/socket.h>

#include <fmt/format.h>

#include <cstring>

#include "fssim/devices/telemetry.hpp"
#include "fssim/lab/lab_log.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "py_common.hpp"

namespace fssim::py {
namespace {

using Json = nlohmann::ordered_json;
// A record as Python sees it: (t_ns, stream, link, src_addr, src_port, dst_addr, dst_port,
// payload bytes).
using PyRecord =
    std::tuple<int64_t, std::string, int, std::string, int, std::string, int, pyb::bytes>;

pyb::bytes bytesOf(std::span<const uint8_t> b) {
  return pyb::bytes(reinterpret_cast<const char*>(b.data()), b.size());
}

std::span<const uint8_t> spanOf(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

twin::Endpoint endpointOf(const std::string& addr, int port, const char* what) {
  const auto a = twin::Ipv4::parse(addr);
  if (!a) throw std::invalid_argument(std::string(what) + ": '" + addr + "' is not a.b.c.d");
  if (port < 0 || port > 65535) throw std::invalid_argument(std::string(what) + ": bad port");
  return {*a, port};
}

lab::Stream streamOf(const std::string& s) {
  for (lab::Stream k : {lab::Stream::Command, lab::Stream::Telemetry, lab::Stream::Vicon})
    if (s == lab::toString(k)) return k;
  throw std::invalid_argument("stream '" + s + "' is not command, telemetry or vicon");
}

pyb::object decodeTelemetry(const pyb::bytes& b) {
  const std::string s = b;
  if (s.size() != devices::Datagram{}.size()) return pyb::none();
  devices::Datagram d{};
  std::memcpy(d.data(), s.data(), d.size());
  const auto t = devices::parseTelemetry(d);
  if (!t) return pyb::none();
  return pyb::make_tuple(t->position, t->velocity, t->torque);
}

pyb::object decodeVicon(const pyb::bytes& b) {
  const std::string s = b;
  const auto v = twin::decodeViconDatagram(spanOf(s));
  if (!v) return pyb::none();
  pyb::list objects;
  for (const auto& o : v->objects)
    objects.append(pyb::make_tuple(std::string(o.nameView()), o.trans_mm, o.rot_rad));
  return pyb::make_tuple(v->frame, objects);
}

lab::Record recordOf(const PyRecord& p) {
  lab::Record r;
  r.t_ns = std::get<0>(p);
  r.stream = streamOf(std::get<1>(p));
  r.link = std::get<2>(p);
  r.src = endpointOf(std::get<3>(p), std::get<4>(p), "src");
  r.dst = endpointOf(std::get<5>(p), std::get<6>(p), "dst");
  const std::string payload = std::get<7>(p);
  if (payload.size() > static_cast<std::size_t>(lab::kMaxPayload))
    throw pyb::value_error(fmt::format("a payload of {} bytes: a UDP datagram holds at most {}",
                                       payload.size(), lab::kMaxPayload));
  r.payload.assign(payload.begin(), payload.end());
  return r;
}

void writeLog(const std::filesystem::path& dir, const std::string& testbed,
              const std::string& source, const pyb::dict& clock, const pyb::dict& checks,
              const pyb::dict& extra, const std::vector<PyRecord>& records) {
  lab::LabLog log;
  log.manifest.layout = lab::layoutOf(testbed);
  log.manifest.source = source;
  const pyb::module_ json = pyb::module_::import("json");
  const auto toJson = [&](const pyb::dict& d) {
    return Json::parse(json.attr("dumps")(d).cast<std::string>());
  };
  log.manifest.clock = toJson(clock);
  log.manifest.checks = toJson(checks);
  log.manifest.extra = toJson(extra);
  const int n = static_cast<int>(log.manifest.layout.links.size());
  for (const auto& p : records) {
    log.records.push_back(recordOf(p));
    const lab::Record& r = log.records.back();
    if (r.stream != lab::Stream::Vicon ? (r.link < 0 || r.link >= n) : r.link != -1)
      throw std::invalid_argument("a record's link is not one of the testbed's (-1 for vicon)");
  }
  pyb::gil_scoped_release release;
  lab::writeLabLog(dir, log);
}

pyb::dict readLog(const std::filesystem::path& dir) {
  const lab::LabLog log = lab::readLabLog(dir);
  pyb::list records;
  for (const auto& r : log.records)
    records.append(PyRecord{r.t_ns, lab::toString(r.stream), r.link, r.src.addr.str(), r.src.port,
                            r.dst.addr.str(), r.dst.port, bytesOf(r.payload)});
  pyb::dict out;
  out["manifest"] = fromJsonText(lab::manifestJson(log.manifest, log.records).dump());
  out["records"] = records;
  return out;
}

}  // namespace

void bindLab(pyb::module_& m) {
  m.def(
      "_lab_encode_command", [](float v) { return bytesOf(devices::encodeCommand(v)); },
      pyb::arg("rad_per_s"), "The 4-byte velocity command (float32 LE) [rad/s].");
  m.def(
      "_lab_decode_command",
      [](const pyb::bytes& b) -> pyb::object {
        const std::string s = b;
        if (s.size() != 4) return pyb::none();
        std::array<uint8_t, 4> a{};
        std::memcpy(a.data(), s.data(), 4);
        return pyb::float_(devices::decodeCommand(a));
      },
      pyb::arg("payload"), "A command datagram's velocity [rad/s]; None unless 4 bytes.");
  m.def(
      "_lab_encode_telemetry",
      [](float p, float v, float t) { return bytesOf(devices::encodeTelemetry(p, v, t)); },
      pyb::arg("position"), pyb::arg("velocity"), pyb::arg("torque"),
      "A link's 16-byte telemetry datagram, with the firmware's checksum.");
  m.def("_lab_decode_telemetry", &decodeTelemetry, pyb::arg("payload"),
        "(position [rad], velocity [rad/s], torque [N m]) of a telemetry datagram; None when\n"
        "it is not 16 bytes or its checksum fails (devices::parseTelemetry).");
  m.def("_lab_decode_vicon", &decodeVicon, pyb::arg("payload"),
        "(frame, [(name, (x, y, z) [mm], (rx, ry, rz) [rad]), ...]) of a Vicon Tracker datagram;\n"
        "None when it is malformed (twin::decodeViconDatagram).");
  m.def(
      "_lab_layout",
      [](const std::string& testbed) {
        const lab::LabLayout l = lab::layoutOf(testbed);
        pyb::dict d;
        d["testbed"] = l.testbed;
        d["testbed_hash"] = l.testbed_hash;
        d["links"] = l.links;
        d["vicon_objects"] = l.vicon_objects;
        d["max_command"] = l.max_command;  // what sendVelocityCommand refuses beyond
        return d;
      },
      pyb::arg("testbed"), "The log layout of a testbed: link and Vicon object names, hash.");
  m.def("_lab_write_log", &writeLog, pyb::arg("dir"), pyb::arg("testbed"), pyb::arg("source"),
        pyb::arg("clock"), pyb::arg("checks"), pyb::arg("extra"), pyb::arg("records"),
        "Writes a lab log folder (datagrams.csv, manifest.json) atomically.");
  m.def("_lab_read_log", &readLog, pyb::arg("dir"),
        "Reads a lab log folder: {'manifest': dict, 'records': [(t_ns, stream, link, src_addr,\n"
        "src_port, dst_addr, dst_port, payload), ...]}.");
  m.attr("_lab_timestamp_option") = pyb::make_tuple(SOL_SOCKET, SO_TIMESTAMPNS, SCM_TIMESTAMPNS);
  m.attr("_lab_max_payload") = lab::kMaxPayload;
  m.attr("_lab_vicon_max_datagram") = twin::kViconMaxDatagram;
}

}  // namespace fssim::py
