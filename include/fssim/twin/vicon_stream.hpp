#pragma once
/// @file vicon_stream.hpp
/// @brief The Vicon Tracker "UDP Object Stream" (the datagrams lab software and public parsers
/// read), encoder and decoder, and the objects the twin streams: the base and each end effector,
/// from the scenario's motion capture (fssim/devices/mocap.hpp, with its noise).
///
/// One datagram, little-endian:
///
/// | offset | size | field |
/// |---|---|---|
/// | 0 | 4 | uint32 frame number |
/// | 4 | 1 | uint8 item count n |
/// | 5 + 75 j | 1 | uint8 item id (0 = object) |
/// | 6 + 75 j | 2 | uint16 item data size (72) |
/// | 8 + 75 j | 24 | object name, NUL-padded |
/// | 32 + 75 j | 48 | float64 TransX, TransY, TransZ [mm], RotX, RotY, RotZ [rad] |
///
/// A frame with more objects than fit one datagram of at most kViconMaxDatagram bytes is sent
/// as several datagrams with the same frame number. The rotation is Euler XYZ (R = Rx Ry Rz).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fssim/devices/mocap.hpp"
#include "fssim/simulation/simulation.hpp"

namespace fssim::twin {

inline constexpr int kViconItemId = 0;
inline constexpr int kViconNameSize = 24;
inline constexpr int kViconItemDataSize = kViconNameSize + 6 * 8;  ///< 72
inline constexpr int kViconHeaderSize = 5;
inline constexpr int kViconItemSize = 3 + kViconItemDataSize;  ///< id, size, data: 75
inline constexpr int kViconMaxDatagram = 1024;
inline constexpr int kViconMaxItems = (kViconMaxDatagram - kViconHeaderSize) / kViconItemSize;

struct ViconObject {
  std::array<char, kViconNameSize> name{};  ///< NUL-padded (at most 23 characters kept)
  std::array<double, 3> trans_mm{};         ///< TransX, TransY, TransZ [mm] in I
  std::array<double, 3> rot_rad{};          ///< RotX, RotY, RotZ [rad], Euler XYZ

  void setName(std::string_view s);
  std::string_view nameView() const;
};

/// Writes the datagram of `objects` (at most kViconMaxItems) for `frame` into `out` (at least
/// kViconHeaderSize + kViconItemSize * objects.size() bytes); returns its length.
int encodeViconDatagram(uint32_t frame, std::span<const ViconObject> objects,
                        std::span<uint8_t> out);

struct ViconDatagram {
  uint32_t frame = 0;
  std::vector<ViconObject> objects;
};

/// Decodes one datagram; nullopt when it is malformed (shorter than its header or its items, an
/// object item whose data size is not 72, trailing bytes). Items of other ids are skipped by
/// their data size, as Tracker's clients do.
std::optional<ViconDatagram> decodeViconDatagram(std::span<const uint8_t> bytes);

/// The names of the objects the twin streams for `tb`: `base`, then `<leaf>_ee` for each leaf
/// link in link order (the model's end-effector sites). Lab logs name them (fssim/lab).
std::vector<std::string> viconObjectNames(const Testbed& tb);

/// Euler XYZ angles (R = Rx(a) Ry(b) Rz(c)) of a row-major rotation matrix [rad].
std::array<double, 3> eulerXYZ(const double* R);

/// The objects the twin streams, from a motion capture of the simulation's model with the
/// scenario's noise: `base` and `<leaf>_ee` (the model's site names). TransX, TransY and RotZ
/// are the mocap sample (with its noise); TransZ and RotX, RotY are the sites' true values (the
/// mocap's noise model is planar). Its noise comes from a random stream of its own (kStream),
/// so streaming never changes the scenario's captures (those of `fssim run`).
class ViconObjects {
 public:
  static constexpr uint64_t kStream = 0x7669636f6eull;  ///< "vicon"
  explicit ViconObjects(const Simulation& sim);
  /// Samples the motion capture of `sim` now (drawing its noise) into objects().
  void capture(const Simulation& sim);
  std::span<const ViconObject> objects() const { return objects_; }

 private:
  std::vector<int> sites_;  ///< base marker, then each leaf's end-effector site
  std::vector<ViconObject> objects_;
  devices::Mocap mocap_;
  devices::MocapSample sample_;
};

}  // namespace fssim::twin
