#include "fssim/twin/vicon_stream.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace fssim::twin {

namespace {

// Little-endian fields, independent of the host's byte order.
void putLE(uint8_t* b, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint64_t getLE(const uint8_t* b, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(b[i]) << (8 * i);
  return v;
}

}  // namespace

void ViconObject::setName(std::string_view s) {
  name.fill('\0');
  std::memcpy(name.data(), s.data(), std::min<std::size_t>(s.size(), kViconNameSize - 1));
}

std::string_view ViconObject::nameView() const {
  const auto end = std::find(name.begin(), name.end(), '\0');
  return {name.data(), static_cast<std::size_t>(end - name.begin())};
}

int encodeViconDatagram(uint32_t frame, std::span<const ViconObject> objects,
                        std::span<uint8_t> out) {
  const std::size_t n = objects.size();
  const std::size_t len = kViconHeaderSize + kViconItemSize * n;
  if (n > static_cast<std::size_t>(kViconMaxItems) || out.size() < len)
    throw std::invalid_argument("encodeViconDatagram: too many objects for one datagram");
  uint8_t* b = out.data();
  putLE(b, frame, 4);
  b[4] = static_cast<uint8_t>(n);
  b += kViconHeaderSize;
  for (const ViconObject& o : objects) {
    b[0] = kViconItemId;
    putLE(b + 1, kViconItemDataSize, 2);
    std::memcpy(b + 3, o.name.data(), kViconNameSize);
    uint8_t* v = b + 3 + kViconNameSize;
    for (int k = 0; k < 3; ++k) putLE(v + 8 * k, std::bit_cast<uint64_t>(o.trans_mm[k]), 8);
    for (int k = 0; k < 3; ++k) putLE(v + 24 + 8 * k, std::bit_cast<uint64_t>(o.rot_rad[k]), 8);
    b += kViconItemSize;
  }
  return static_cast<int>(len);
}

std::optional<ViconDatagram> decodeViconDatagram(std::span<const uint8_t> bytes) {
  if (bytes.size() < static_cast<std::size_t>(kViconHeaderSize)) return std::nullopt;
  ViconDatagram d;
  d.frame = static_cast<uint32_t>(getLE(bytes.data(), 4));
  const int count = bytes[4];
  std::size_t at = kViconHeaderSize;
  for (int j = 0; j < count; ++j) {
    if (at + 3 > bytes.size()) return std::nullopt;
    const int id = bytes[at];
    const std::size_t size = getLE(&bytes[at + 1], 2);
    at += 3;
    if (at + size > bytes.size()) return std::nullopt;
    if (id == kViconItemId) {
      if (size != static_cast<std::size_t>(kViconItemDataSize)) return std::nullopt;
      ViconObject o;
      std::memcpy(o.name.data(), &bytes[at], kViconNameSize);
      o.name.back() = '\0';
      const uint8_t* v = &bytes[at + kViconNameSize];
      for (int k = 0; k < 3; ++k) o.trans_mm[k] = std::bit_cast<double>(getLE(v + 8 * k, 8));
      for (int k = 0; k < 3; ++k) o.rot_rad[k] = std::bit_cast<double>(getLE(v + 24 + 8 * k, 8));
      d.objects.push_back(o);
    }
    at += size;
  }
  if (at != bytes.size()) return std::nullopt;
  return d;
}

std::array<double, 3> eulerXYZ(const double* R) {
  // R = Rx(a) Ry(b) Rz(c): R02 = sin b, R12 = -sin a cos b, R22 = cos a cos b,
  // R01 = -cos b sin c, R00 = cos b cos c.
  return {std::atan2(-R[5], R[8]), std::asin(std::clamp(R[2], -1.0, 1.0)), std::atan2(-R[1], R[0])};
}

ViconObjects::ViconObjects(const Simulation& sim)
    : mocap_(sim.model(), sim.scenario().devices.mocap, sim.scenario().seed, kStream) {
  const ModelIndex& ix = sim.model().index();
  const Testbed& tb = sim.model().testbed();
  const std::vector<std::string> names = viconObjectNames(tb);
  sites_.push_back(ix.base_marker_site);
  objects_.emplace_back().setName(names[0]);
  for (std::size_t k = 0; k < ix.ee_site.size(); ++k) {
    sites_.push_back(ix.ee_site[k]);
    objects_.emplace_back().setName(names[k + 1]);  // leaf_link[k]: the k-th leaf
  }
}

std::vector<std::string> viconObjectNames(const Testbed& tb) {
  std::vector<std::string> names{"base"};
  for (const auto& L : tb.links)
    if (L.isLeaf()) names.push_back(L.name + "_ee");
  return names;
}

void ViconObjects::capture(const Simulation& sim) {
  mocap_.capture(sim.mj(), sim.data(), sample_);
  const mjData* d = sim.data();
  for (std::size_t j = 0; j < objects_.size(); ++j) {
    const devices::Pose2& p = j == 0 ? sample_.base : sample_.ee[j - 1];
    const int s = sites_[j];
    ViconObject& o = objects_[j];
    o.trans_mm = {p.x * 1e3, p.y * 1e3, d->site_xpos[3 * s + 2] * 1e3};
    const std::array<double, 3> e = eulerXYZ(d->site_xmat + 9 * s);
    o.rot_rad = {e[0], e[1], p.theta};
  }
}

}  // namespace fssim::twin
