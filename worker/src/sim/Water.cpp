#include "sim/Water.hpp"

#include <ode/ode.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>

#include "sim/Model.hpp"
#include "sinew/common/Error.hpp"

namespace sinew::worker {
namespace {

constexpr double kPi = std::numbers::pi;

// Half extents of the box whose faces carry the patches, and the area each
// face presents to a flow along its normal (the shape's projected area).
struct FaceLayout {
  Vec3 half{};
  Vec3 area{};  // m^2, of the faces normal to x, y, z
  double volume = 0.0;
};

FaceLayout layout(const BodyModel& b) {
  FaceLayout f;
  switch (b.shape) {
    case v1::Body::BOX:
      f.half = {b.size[0] / 2, b.size[1] / 2, b.size[2] / 2};
      f.area = {b.size[1] * b.size[2], b.size[0] * b.size[2], b.size[0] * b.size[1]};
      f.volume = b.size[0] * b.size[1] * b.size[2];
      break;
    case v1::Body::CAPSULE: {
      const double r = b.size[0];
      const double l = b.size[2];
      const double side = 2 * r * l + kPi * r * r;
      f.half = {r, r, l / 2 + r};
      f.area = {side, side, kPi * r * r};
      f.volume = kPi * r * r * l + 4.0 / 3.0 * kPi * r * r * r;
      break;
    }
    case v1::Body::SPHERE: {
      const double r = b.size[0];
      f.half = {r, r, r};
      f.area = {kPi * r * r, kPi * r * r, kPi * r * r};
      f.volume = 4.0 / 3.0 * kPi * r * r * r;
      break;
    }
  }
  return f;
}

// n x n patches on each of the six faces, each with its share of the area.
void add_patches(const FaceLayout& f, int n, double per_area, std::vector<DragPatch>& out) {
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3;
    const int v = (axis + 2) % 3;
    const double c = per_area * f.area[axis] / (n * n);
    for (double sign : {1.0, -1.0}) {
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          Vec3 r{};
          r[axis] = sign * f.half[axis];
          r[u] = f.half[u] * (2.0 * (a + 0.5) / n - 1.0);
          r[v] = f.half[v] * (2.0 * (b + 0.5) / n - 1.0);
          Vec3 normal{};
          normal[axis] = sign;
          DragPatch p;
          p.j << normal[0], normal[1], normal[2], r[1] * normal[2] - r[2] * normal[1],
              r[2] * normal[0] - r[0] * normal[2], r[0] * normal[1] - r[1] * normal[0];
          p.c = c;
          p.centre = r;
          out.push_back(p);
        }
      }
    }
  }
}

Mat6 mass_matrix(const BodyModel& b, double total) {
  dMass m;
  switch (b.shape) {
    case v1::Body::BOX:
      dMassSetBoxTotal(&m, total, b.size[0], b.size[1], b.size[2]);
      break;
    case v1::Body::CAPSULE:
      dMassSetCapsuleTotal(&m, total, 3, b.size[0], b.size[2]);
      break;
    case v1::Body::SPHERE:
      dMassSetSphereTotal(&m, total, b.size[0]);
      break;
  }
  Mat6 out = Mat6::Zero();
  out(0, 0) = out(1, 1) = out(2, 2) = m.mass;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      out(3 + r, 3 + c) = m.I[r * 4 + c];  // dMatrix3: rows of 4
  }
  return out;
}

Vec3 horizontal(double speed, double deg) {
  const double a = deg * kPi / 180.0;
  return {speed * std::cos(a), speed * std::sin(a), 0.0};
}

}  // namespace

WaterModel compile_water(const v1::ScenarioConfig& scenario, double gravity,
                         const std::vector<BodyModel>& bodies) {
  WaterModel w;
  w.enabled = scenario.medium() == v1::ScenarioConfig::WATER;
  if (!w.enabled)
    return w;
  const auto& cfg = scenario.water();
  const auto& flow = cfg.flow();
  for (double v :
       {cfg.depth(), cfg.density(), cfg.drag_coefficient(), cfg.linear_drag(), cfg.added_mass(),
        flow.speed(), flow.from_deg(), flow.sweep_max_deg(), flow.sweep_period()}) {
    if (!std::isfinite(v))
      throw ConfigError("scenario.water: every value must be a finite number");
  }
  if (cfg.face_divisions() < 1 || cfg.face_divisions() > 8)
    throw ConfigError("scenario.water.face_divisions: must be within 1..8");
  if (!(flow.sweep_period() > 0) || !(flow.sweep_max_deg() >= 0 && flow.sweep_max_deg() < 90))
    throw ConfigError("scenario.water.flow: sweep_period must be > 0, sweep_max_deg in 0..89");
  w.surface = cfg.depth();
  w.density = cfg.density();
  w.gravity = gravity;
  w.quadratic = cfg.drag_law() == v1::WaterConfig::QUADRATIC;
  w.buoyancy = cfg.buoyancy();
  w.flow = flow.kind();
  if (w.flow != v1::FlowConfig::STILL) {
    // The water comes from from_deg, so it moves the opposite way.
    w.flow_base = horizontal(-flow.speed(), flow.from_deg());
    if (w.flow == v1::FlowConfig::SWEEPING) {
      const double side = flow.speed() * std::tan(flow.sweep_max_deg() * kPi / 180.0);
      w.flow_side = horizontal(side, flow.from_deg() + 90.0);
      w.sweep_rate = 2.0 * kPi / flow.sweep_period();
    }
  }
  const double per_area =
      w.quadratic ? 0.5 * cfg.density() * cfg.drag_coefficient() : cfg.linear_drag();
  const int n = cfg.face_divisions();
  for (const BodyModel& b : bodies) {
    const FaceLayout f = layout(b);
    BodyWater bw;
    bw.first_patch = static_cast<int>(w.patches.size());
    add_patches(f, n, per_area, w.patches);
    bw.patches = static_cast<int>(w.patches.size()) - bw.first_patch;
    bw.volume = f.volume;
    bw.added_mass = cfg.added_mass() * cfg.density() * f.volume;
    bw.mass = mass_matrix(b, b.mass + bw.added_mass);
    w.bodies.push_back(bw);
  }
  return w;
}

Vec3 flow_velocity(const WaterModel& water, double t) {
  if (water.flow != v1::FlowConfig::SWEEPING)
    return water.flow_base;
  const double s = std::sin(water.sweep_rate * t);
  return {water.flow_base[0] + s * water.flow_side[0], water.flow_base[1] + s * water.flow_side[1],
          water.flow_base[2] + s * water.flow_side[2]};
}

bool drag_wrench(const WaterModel& water, const BodyWater& body, const Vec6& u, double dt,
                 const double* up, double height, Vec6& out) {
  Mat6 d = Mat6::Zero();  // sum of k J J^T over the active patches
  bool any = false;
  const int end = body.first_patch + body.patches;
  for (int p = body.first_patch; p < end; ++p) {
    const DragPatch& patch = water.patches[static_cast<std::size_t>(p)];
    const double vn = patch.j.dot(u);
    if (!(vn > 0.0))
      continue;
    if (up != nullptr &&
        !(height + up[0] * patch.centre[0] + up[1] * patch.centre[1] + up[2] * patch.centre[2] <
          water.surface))
      continue;
    const double k = water.quadratic ? patch.c * vn : patch.c;
    d.noalias() += k * patch.j * patch.j.transpose();
    any = true;
  }
  if (!any)
    return false;
  const Vec6 next = (body.mass + dt * d).llt().solve(body.mass * u);
  out.noalias() = -d * next;
  return true;
}

}  // namespace sinew::worker
