// The data format's encodings (data_json.hpp).
#include "view/data_json.hpp"

namespace fssim::view {

using ojson = nlohmann::ordered_json;

std::string base64(const unsigned char* p, std::size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const unsigned v =
        (p[i] << 16) | ((i + 1 < n ? p[i + 1] : 0) << 8) | (i + 2 < n ? p[i + 2] : 0);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < n ? k[(v >> 6) & 63] : '=';
    out += i + 2 < n ? k[v & 63] : '=';
  }
  return out;
}

std::string f32(const std::vector<float>& v) {
  return base64(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(float));
}
std::string f32(const std::vector<double>& v) {
  std::vector<float> f(v.begin(), v.end());
  return f32(f);
}
std::string f64(const std::vector<double>& v) {
  return base64(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(double));
}

ojson plotJson(const Plot& p) {
  ojson y = ojson::array();
  for (const auto& s : p.y) y.push_back(f32(s));
  return {{"id", p.id},
          {"title", p.title},
          {"unit", p.unit},
          {"source", p.source},
          {"shown", p.shown},
          {"labels", p.labels},
          {"source_rows", p.source_rows},
          {"t", f64(p.t)},
          {"y", y}};
}

ojson framesJson(const FrameSet& f, int source_rows) {
  return {{"count", f.t.size()},
          {"stride", f.stride},
          {"source_rows", source_rows},
          {"bodies", f.bodies},
          {"sites", f.sites},
          {"camera_count", f.ncam},
          {"t", f64(f.t)},
          {"pose", f32(f.body_pose)},
          {"site_pos", f32(f.site_pos)},
          {"camera_pose", f32(f.camera_pose)},
          {"ghost", f.ghost_pose.empty() ? ojson(nullptr) : ojson(f32(f.ghost_pose))},
          {"thruster_count", f.nthrust},
          {"thrust", f32(f.thrust)}};
}

}  // namespace fssim::view
