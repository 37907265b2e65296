// The lab log folder: datagrams.csv and manifest.json (fssim/lab/lab_log.hpp, docs/LAB_LOGS.md).
#include "fssim/lab/lab_log.hpp"

#include <fmt/format.h>

#include <charconv>
#include <fstream>

#include "fssim/lab/log_checks.hpp"
#include "fssim/model/servo_params.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/sweep/param_space.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/csv.hpp"
#include "fssim/util/data_paths.hpp"
#include "fssim/util/error.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::lab {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

const char* const kColumns[] = {"record",   "t_ns",     "stream",   "link", "src_addr",
                                "src_port", "dst_addr", "dst_port", "size", "payload"};

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;  // upper case is refused: one spelling of each payload
}

// An integer cell in [lo, hi], else InputError at the cell.
int64_t integerCell(const CsvTable& t, std::size_t row, int col, int64_t lo, int64_t hi) {
  const std::string& s = t.text(row, col);
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || end != s.data() + s.size() || v < lo || v > hi)
    throw InputError(t.file, t.lines[row], t.header[static_cast<std::size_t>(col)],
                     fmt::format("'{}' is not an integer in [{}, {}]", s, lo, hi));
  return v;
}

twin::Ipv4 addressCell(const CsvTable& t, std::size_t row, int col) {
  const std::string& s = t.text(row, col);
  const auto a = twin::Ipv4::parse(s);
  if (!a)
    throw InputError(t.file, t.lines[row], t.header[static_cast<std::size_t>(col)],
                     fmt::format("'{}' is not an IPv4 address a.b.c.d", s));
  return *a;
}

Stream streamCell(const CsvTable& t, std::size_t row, int col) {
  const std::string& s = t.text(row, col);
  for (Stream k : {Stream::Command, Stream::Telemetry, Stream::Vicon})
    if (s == toString(k)) return k;
  throw InputError(t.file, t.lines[row], "stream",
                   fmt::format("'{}' is not a stream: command, telemetry or vicon", s));
}

std::vector<uint8_t> payloadCell(const CsvTable& t, std::size_t row, int col, int64_t size) {
  const std::string& s = t.text(row, col);
  if (s.size() != static_cast<std::size_t>(2 * size))
    throw InputError(t.file, t.lines[row], "payload",
                     fmt::format("{} hex digits for a size of {} bytes", s.size(), size));
  std::vector<uint8_t> out(static_cast<std::size_t>(size));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const int hi = hexDigit(s[2 * i]), lo = hexDigit(s[2 * i + 1]);
    if (hi < 0 || lo < 0)
      throw InputError(
          t.file, t.lines[row], "payload",
          fmt::format("'{}' at digit {} is not lowercase hex", s.substr(2 * i, 2), 2 * i));
    out[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return out;
}

Record recordOf(const CsvTable& t, std::size_t r, const std::vector<int>& c, int links) {
  if (integerCell(t, r, c[0], 0, INT64_MAX) != static_cast<int64_t>(r))
    throw InputError(
        t.file, t.lines[r], "record",
        fmt::format("record {} out of order (rows are numbered 0, 1, ...)", t.text(r, c[0])));
  Record rec;
  rec.t_ns = integerCell(t, r, c[1], 0, INT64_MAX);  // a host clock since 1970
  rec.stream = streamCell(t, r, c[2]);
  if (rec.stream == Stream::Vicon)
    rec.link = static_cast<int>(integerCell(t, r, c[3], -1, -1));
  else
    rec.link = static_cast<int>(integerCell(t, r, c[3], 0, links - 1));
  rec.src = {addressCell(t, r, c[4]), static_cast<int>(integerCell(t, r, c[5], 0, 65535))};
  rec.dst = {addressCell(t, r, c[6]), static_cast<int>(integerCell(t, r, c[7], 0, 65535))};
  const int64_t size = integerCell(t, r, c[8], 0, kMaxPayload);
  rec.payload = payloadCell(t, r, c[9], size);
  return rec;
}

std::vector<std::string> stringList(const Json& j, const std::string& file, const char* key) {
  if (!j.contains(key) || !j[key].is_array())
    throw InputError(file, 0, key, "missing, or not a list of names");
  std::vector<std::string> out;
  for (const auto& v : j[key]) {
    if (!v.is_string()) throw InputError(file, 0, key, "not a list of names");
    out.push_back(v.get<std::string>());
  }
  return out;
}

std::string stringKey(const Json& j, const std::string& file, const char* key) {
  if (!j.contains(key) || !j[key].is_string()) throw InputError(file, 0, key, "missing text");
  return j[key].get<std::string>();
}

Manifest manifestOf(const Json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() ||
      j["format"].get<std::string>() != kFormat)
    throw InputError(file, 0, "format", fmt::format("not a lab log (format '{}')", kFormat));
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<int64_t>() > kFormatVersion || j["version"].get<int64_t>() < 1)
    throw InputError(file, 0, "version",
                     fmt::format("a version this build reads (1 to {})", kFormatVersion));
  Manifest m;
  m.fssim_version = stringKey(j, file, "fssim_version");
  m.git_revision = stringKey(j, file, "git_revision");
  m.source = stringKey(j, file, "source");
  m.layout.testbed = stringKey(j, file, "testbed");
  m.layout.testbed_hash = stringKey(j, file, "testbed_hash");
  m.layout.links = stringList(j, file, "links");
  m.layout.vicon_objects = stringList(j, file, "vicon_objects");
  for (const char* key : {"clock", "checks"})
    if (j.contains(key) && !j[key].is_object())
      throw InputError(file, 0, key, "not an object of named entries");
  m.clock = j.value("clock", Json::object());
  m.checks = j.value("checks", Json::object());
  for (const auto& [k, v] : j.items())
    if (!Json{"format", "version", "fssim_version", "git_revision", "source", "testbed",
              "testbed_hash", "links", "vicon_objects", "clock", "checks", "records"}
             .contains(k))
      m.extra[k] = v;
  return m;
}

}  // namespace

const char* toString(Stream s) {
  switch (s) {
    case Stream::Command:
      return "command";
    case Stream::Telemetry:
      return "telemetry";
    case Stream::Vicon:
      return "vicon";
  }
  return "?";
}

std::string fileHash(const fs::path& file) {
  return fmt::format("fnv1a64:{:016x}", sweep::fnv1a(readFile(file)));
}

LabLayout layoutOf(const std::string& testbed) {
  const fs::path path = fs::exists(testbed) ? fs::path(testbed) : shippedFile(testbed);
  const Testbed tb = loadTestbed(path.string());
  LabLayout l;
  l.testbed = testbed;
  l.testbed_hash = fileHash(path);
  l.vicon_objects = twin::viconObjectNames(tb);
  for (const auto& L : tb.links) {
    l.links.push_back(L.name);
    l.max_command.push_back(maxVelocityCommand(L.servo));
  }
  return l;
}

std::string hexOf(std::span<const uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s(2 * bytes.size(), '0');
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    s[2 * i] = kDigits[bytes[i] >> 4];
    s[2 * i + 1] = kDigits[bytes[i] & 15];
  }
  return s;
}

std::string datagramsCsv(const std::vector<Record>& records) {
  std::string out;
  for (const char* c : kColumns) out += std::string(out.empty() ? "" : ",") + c;
  out += "\n";
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", i, r.t_ns, toString(r.stream), r.link,
                       r.src.addr.str(), r.src.port, r.dst.addr.str(), r.dst.port, r.payload.size(),
                       hexOf(r.payload));
  }
  return out;
}

Json manifestJson(const Manifest& m, const std::vector<Record>& records) {
  const Provenance p = provenance();
  Json j;
  j["format"] = kFormat;
  j["version"] = kFormatVersion;
  j["fssim_version"] = p.fssim_version;
  j["git_revision"] = p.git_revision;
  j["source"] = m.source;
  j["testbed"] = m.layout.testbed;
  j["testbed_hash"] = m.layout.testbed_hash;
  j["links"] = m.layout.links;
  j["vicon_objects"] = m.layout.vicon_objects;
  j["clock"] = m.clock;
  j["records"] = records.size();
  Json checks = checksOf(records, m.layout);
  for (const auto& [k, v] : m.checks.items()) checks[k] = v;
  j["checks"] = checks;
  for (const auto& [k, v] : m.extra.items()) j[k] = v;
  return j;
}

void writeLabLog(const fs::path& dir, const LabLog& log) {
  writeFileSetAtomic(dir,
                     {{kDatagramsFile, datagramsCsv(log.records)},
                      {kManifestFile, manifestJson(log.manifest, log.records).dump(2) + "\n"}});
}

LabLog readLabLog(const fs::path& dir) {
  const fs::path mpath = dir / kManifestFile;
  Json j;
  try {
    j = Json::parse(readFile(mpath));
  } catch (const Json::exception& e) {
    throw InputError(mpath.string(), 0, "", fmt::format("not JSON: {}", e.what()));
  } catch (const std::runtime_error& e) {
    throw InputError(mpath.string(), 0, "", e.what(), ErrorKind::Io);
  }
  LabLog log;
  log.manifest = manifestOf(j, mpath.string());
  const CsvTable t = readCsv(dir / kDatagramsFile);
  std::vector<int> c;
  for (const char* name : kColumns) c.push_back(t.require(name));
  const int links = static_cast<int>(log.manifest.layout.links.size());
  for (std::size_t r = 0; r < t.rows.size(); ++r) log.records.push_back(recordOf(t, r, c, links));
  if (j.contains("records") && j["records"] != log.records.size())
    throw InputError(mpath.string(), 0, "records",
                     fmt::format("{} records, but {} holds {}", j["records"].dump(), kDatagramsFile,
                                 log.records.size()));
  return log;
}

}  // namespace fssim::lab
