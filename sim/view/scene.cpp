#include "fssim/view/scene.hpp"

#include <algorithm>
#include <string>

#include "fssim/model/mjcf.hpp"
#include "fssim/render/palette.hpp"
#include "fssim/render/render_job.hpp"
#include "render/scene_decor.hpp"

namespace fssim::view {

namespace {

using ojson = nlohmann::ordered_json;

ojson vec(const mjtNum* v, int n) {
  ojson a = ojson::array();
  for (int k = 0; k < n; ++k) a.push_back(static_cast<double>(static_cast<float>(v[k])));
  return a;
}
ojson vecf(const float* v, int n) {
  ojson a = ojson::array();
  for (int k = 0; k < n; ++k) a.push_back(static_cast<double>(v[k]));
  return a;
}

std::string name(const mjModel* m, mjtObj type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : "";
}

const char* geomType(int type) {
  switch (type) {
    case mjGEOM_PLANE:
      return "plane";
    case mjGEOM_SPHERE:
      return "sphere";
    case mjGEOM_CAPSULE:
      return "capsule";
    case mjGEOM_ELLIPSOID:
      return "ellipsoid";
    case mjGEOM_CYLINDER:
      return "cylinder";
    case mjGEOM_BOX:
      return "box";
    default:
      return nullptr;
  }
}

// Mean colour of a texture (RGB bytes), so a textured material (the granite) keeps its tone.
void textureMean(const mjModel* m, int tex, float rgb[3]) {
  const long n = static_cast<long>(m->tex_width[tex]) * m->tex_height[tex];
  const mjtByte* p = m->tex_rgb + m->tex_adr[tex];
  double sum[3] = {0, 0, 0};
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) sum[k] += p[3 * i + k];
  for (int k = 0; k < 3; ++k) rgb[k] = n > 0 ? static_cast<float>(sum[k] / (255.0 * n)) : 1.0f;
}

// MuJoCo's colour rule: the geom's rgba unless it is the default and the geom has a material,
// then the material's (times the mean texture colour when it is textured).
void geomColour(const mjModel* m, int g, float rgba[4], float* specular, float* shininess) {
  const float* gr = m->geom_rgba + 4 * g;
  const bool default_rgba = gr[0] == 0.5f && gr[1] == 0.5f && gr[2] == 0.5f && gr[3] == 1.0f;
  const int mat = m->geom_matid[g];
  std::copy(gr, gr + 4, rgba);
  *specular = 0.5f;
  *shininess = 0.5f;
  if (mat < 0) return;
  *specular = m->mat_specular[mat];
  *shininess = m->mat_shininess[mat];
  if (!default_rgba) return;
  std::copy(m->mat_rgba + 4 * mat, m->mat_rgba + 4 * mat + 4, rgba);
  const int tex = m->mat_texid[mat];
  if (tex >= 0 && m->tex_type[tex] == mjTEXTURE_2D) {
    float mean[3];
    textureMean(m, tex, mean);
    for (int k = 0; k < 3; ++k) rgba[k] *= mean[k];
  }
}

ojson geomsJson(const mjModel* m, ojson* skipped) {
  ojson geoms = ojson::array();
  for (int g = 0; g < m->ngeom; ++g) {
    const char* type = geomType(m->geom_type[g]);
    if (!type) {
      skipped->push_back(name(m, mjOBJ_GEOM, g));
      continue;
    }
    float rgba[4], spec = 0, shin = 0;
    geomColour(m, g, rgba, &spec, &shin);
    geoms.push_back({{"name", name(m, mjOBJ_GEOM, g)},
                     {"body", m->geom_bodyid[g]},
                     {"type", type},
                     {"size", vec(m->geom_size + 3 * g, 3)},
                     {"pos", vec(m->geom_pos + 3 * g, 3)},
                     {"quat", vec(m->geom_quat + 4 * g, 4)},
                     {"rgba", vecf(rgba, 4)},
                     {"specular", spec},
                     {"shininess", shin},
                     {"group", m->geom_group[g]}});
  }
  return geoms;
}

ojson lightsJson(const mjModel* m, const mjData* d) {
  ojson lights = ojson::array();
  for (int l = 0; l < m->nlight; ++l)
    lights.push_back({{"name", name(m, mjOBJ_LIGHT, l)},
                      {"directional", m->light_directional[l] != 0},
                      {"pos", vec(d->light_xpos + 3 * l, 3)},
                      {"dir", vec(d->light_xdir + 3 * l, 3)},
                      {"ambient", vecf(m->light_ambient + 3 * l, 3)},
                      {"diffuse", vecf(m->light_diffuse + 3 * l, 3)},
                      {"specular", vecf(m->light_specular + 3 * l, 3)}});
  return lights;
}

// x y z qw qx qy qz of a frame given by position and rotation matrix (row-major).
void poseFromMat(const mjtNum* pos, const mjtNum* mat, float* out) {
  mjtNum q[4];
  mju_mat2Quat(q, mat);
  for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(pos[k]);
  for (int k = 0; k < 4; ++k) out[3 + k] = static_cast<float>(q[k]);
}

// What the page needs to draw the renders' events (render/scene_decor.hpp): the thrusters'
// nozzles on the base body and exhaust directions in B, the plume's and the rule marker's sizes,
// and the body of each testbed link (its joint anchor is the body's origin).
void addEventsJson(const CompiledModel& cm, ojson* scene) {
  namespace rd = render_detail;
  const mjModel* m = cm.mj();
  const auto& units = cm.testbed().base.actuators.thrusters.units;
  ojson thrusters = ojson::array();
  for (std::size_t k = 0; k < units.size() && k < cm.index().thruster_site.size(); ++k) {
    const int site = cm.index().thruster_site[k];
    const Eigen::Vector3d e = -units[k].direction.normalized();
    thrusters.push_back({{"name", units[k].name},
                         {"body", m->site_bodyid[site]},
                         {"pos", vec(m->site_pos + 3 * site, 3)},
                         {"exhaust", vec(e.data(), 3)}});
  }
  (*scene)["thrusters"] = thrusters;
  (*scene)["plume"] = {{"meters_per_newton", rd::kPlumeMetersPerNewton},
                       {"min_thrust", rd::kPlumeMinThrust},
                       {"radius0", rd::kPlumeRadius0},
                       {"spread", rd::kPlumeSpread},
                       {"core_width", rd::kPlumeCoreWidth},
                       {"core_length", rd::kPlumeCoreLength}};
  (*scene)["rule_mark"] = {{"radius", rd::kRuleMarkRadius},
                           {"lift", rd::kRuleMarkLift},
                           {"seconds", kRuleMarkSeconds}};
  ojson links = ojson::array();
  for (std::size_t i = 0; i < cm.testbed().links.size(); ++i)
    links.push_back({{"name", cm.testbed().links[i].name}, {"body", cm.index().link_body[i]}});
  (*scene)["links"] = links;
}

}  // namespace

std::vector<int> movingBodies(const mjModel* m) {
  std::vector<int> b;
  for (int i = 1; i < m->nbody; ++i)
    if (m->body_weldid[i] != 0) b.push_back(i);
  return b;
}

ojson sceneJson(const CompiledModel& cm) {
  const mjModel* m = cm.mj();
  const MjDataPtr dp(mj_makeData(m));
  const mjData* d = dp.get();
  mj_kinematics(m, dp.get());
  mj_comPos(m, dp.get());
  mj_camlight(m, dp.get());  // light and camera poses
  ojson scene;
  ojson bodies = ojson::array();
  for (int b = 0; b < m->nbody; ++b) {
    ojson body = {{"name", name(m, mjOBJ_BODY, b)},
                  {"parent", m->body_parentid[b]},
                  {"moving", b > 0 && m->body_weldid[b] != 0}};
    if (!body["moving"].get<bool>()) {
      body["pos"] = vec(d->xpos + 3 * b, 3);
      body["quat"] = vec(d->xquat + 4 * b, 4);
    }
    bodies.push_back(body);
  }
  scene["bodies"] = bodies;
  ojson skipped = ojson::array();
  scene["geoms"] = geomsJson(m, &skipped);
  scene["skipped"] = skipped;
  ojson cams = ojson::array();
  for (int c = 0; c < m->ncam; ++c)
    cams.push_back({{"name", name(m, mjOBJ_CAMERA, c)},
                    {"fovy", static_cast<double>(static_cast<float>(m->cam_fovy[c]))}});
  scene["cameras"] = cams;
  scene["lights"] = lightsJson(m, d);
  scene["headlight"] = {{"ambient", vecf(m->vis.headlight.ambient, 3)},
                        {"diffuse", vecf(m->vis.headlight.diffuse, 3)}};
  ojson sites = ojson::array();
  for (int s : cm.index().ee_site) sites.push_back(name(m, mjOBJ_SITE, s));
  scene["trail_sites"] = sites;
  scene["base"] = cm.index().base_body;
  ojson colours = ojson::object();  // the renders' own colour table (render/palette.hpp)
  for (const palette::Named& c : palette::kAll) colours[c.name] = vecf(c.rgba->data(), 4);
  scene["palette"] = colours;
  addEventsJson(cm, &scene);
  scene["extent"] = static_cast<double>(static_cast<float>(m->stat.extent));
  scene["center"] = vec(m->stat.center, 3);
  scene["znear"] = static_cast<double>(m->vis.map.znear * m->stat.extent);
  scene["zfar"] = static_cast<double>(m->vis.map.zfar * m->stat.extent);
  return scene;
}

int frameStride(int rows, int max_frames) {
  if (max_frames < 2 || rows <= max_frames) return 1;
  return (rows - 1 + max_frames - 2) / (max_frames - 1);
}

FramePoser::FramePoser(const CompiledModel& cm)
    : cm_(cm),
      d_(mj_makeData(cm.mj())),
      thrust_col_(cm.testbed().base.actuators.thrusters.units.size(), -1) {}

FrameSet FramePoser::emptyFrames(int stride) const {
  FrameSet f;
  f.stride = std::max(1, stride);
  f.bodies = movingBodies(cm_.mj());
  f.sites = cm_.index().ee_site;
  f.ncam = cm_.mj()->ncam;
  f.nthrust = static_cast<int>(thrust_col_.size());
  return f;
}

void FramePoser::append(const StateTable& s, const std::vector<int>& rows, const StateTable* ghost,
                        FrameSet* f) {
  const mjModel* m = cm_.mj();
  mjData* d = d_.get();
  const StatePoser poser(cm_, s);
  const std::size_t nb = f->bodies.size(), ns = f->sites.size(),
                    nc = static_cast<std::size_t>(f->ncam);
  const std::size_t F0 = f->count(), F = F0 + rows.size();
  f->t.reserve(F);
  f->body_pose.resize(F * nb * 7);
  f->site_pos.resize(F * ns * 3);
  f->camera_pose.resize(F * nc * 7);
  if (ghost) f->ghost_pose.resize(F * 7);
  // The recorded thrust column of each testbed thruster (-1: not recorded: no plume).
  const auto& units = cm_.testbed().base.actuators.thrusters.units;
  for (std::size_t k = 0; k < thrust_col_.size(); ++k) {
    const auto it = std::find(s.thrusters.begin(), s.thrusters.end(), units[k].name);
    thrust_col_[k] = it == s.thrusters.end() ? -1 : static_cast<int>(it - s.thrusters.begin());
  }
  const std::size_t nt = thrust_col_.size();
  f->thrust.resize(F * nt);
  for (std::size_t i = F0; i < F; ++i) {
    const int row = rows[i - F0];
    poser.setRow(row, d);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_camlight(m, d);
    f->t.push_back(s.t[static_cast<std::size_t>(row)]);
    for (std::size_t k = 0; k < nb; ++k) {
      float* b = &f->body_pose[(i * nb + k) * 7];
      for (int c = 0; c < 3; ++c) b[c] = static_cast<float>(d->xpos[3 * f->bodies[k] + c]);
      for (int c = 0; c < 4; ++c) b[3 + c] = static_cast<float>(d->xquat[4 * f->bodies[k] + c]);
    }
    for (std::size_t k = 0; k < ns; ++k)
      for (int c = 0; c < 3; ++c)
        f->site_pos[(i * ns + k) * 3 + c] = static_cast<float>(d->site_xpos[3 * f->sites[k] + c]);
    for (std::size_t k = 0; k < nt; ++k)
      f->thrust[i * nt + k] =
          thrust_col_[k] < 0 ? 0.0f : static_cast<float>(s.thrustAt(row, thrust_col_[k]));
    for (std::size_t c = 0; c < nc; ++c)
      poseFromMat(d->cam_xpos + 3 * c, d->cam_xmat + 9 * c, &f->camera_pose[(i * nc + c) * 7]);
    if (ghost) {
      const BasePose p = interpolateBasePose(*ghost, f->t.back());
      float* g = &f->ghost_pose[i * 7];
      for (int k = 0; k < 3; ++k) g[k] = static_cast<float>(p.p_I_B[k]);
      g[3] = static_cast<float>(p.q_IB.w());
      g[4] = static_cast<float>(p.q_IB.x());
      g[5] = static_cast<float>(p.q_IB.y());
      g[6] = static_cast<float>(p.q_IB.z());
    }
  }
}

FrameSet computeFrames(const CompiledModel& cm, const StateTable& s, int stride,
                       const StateTable* ghost) {
  FramePoser poser(cm);
  FrameSet f = poser.emptyFrames(stride);
  if (s.rows() == 0) return f;
  std::vector<int> rows;
  for (int r = 0; r < s.rows(); r += f.stride) rows.push_back(r);
  if (rows.back() != s.rows() - 1) rows.push_back(s.rows() - 1);
  poser.append(s, rows, ghost, &f);
  return f;
}

}  // namespace fssim::view
