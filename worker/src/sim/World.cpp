#include "sim/World.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace sinew::worker {
namespace {

// Collision categories. The space drops pairs whose bits do not match
// before the near callback runs (docs/physics.md, "Contacts").
constexpr unsigned long kRobotBit = 1;
constexpr unsigned long kGroundBit = 2;
// A body without ground contact: ODE pairs two geoms if either one's
// category matches the other's collide bits, so it gets its own category.
constexpr unsigned long kGhostBit = 4;

// `total`: the body's mass plus, in water, its added mass.
void set_mass(dMass* m, const BodyModel& b, double total) {
  switch (b.shape) {
    case v1::Body::BOX:
      dMassSetBoxTotal(m, total, b.size[0], b.size[1], b.size[2]);
      break;
    case v1::Body::CAPSULE:
      dMassSetCapsuleTotal(m, total, 3, b.size[0], b.size[2]);  // 3: along local z
      break;
    case v1::Body::SPHERE:
      dMassSetSphereTotal(m, total, b.size[0]);
      break;
  }
}

dGeomID make_geom(dSpaceID space, const BodyModel& b) {
  switch (b.shape) {
    case v1::Body::BOX:
      return dCreateBox(space, b.size[0], b.size[1], b.size[2]);
    case v1::Body::CAPSULE:
      return dCreateCapsule(space, b.size[0], b.size[2]);
    case v1::Body::SPHERE:
      return dCreateSphere(space, b.size[0]);
  }
  return nullptr;
}

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// ODE recomputes a universal joint's reference frame each time one axis is
// set, and complains (leaving garbage until the other is set) when the new
// axis is parallel to the current other one. Going through an axis
// perpendicular to both the final axis2 and the current axis2 avoids every
// parallel pair: axis1 := t, axis2 := final, axis1 := final.
void set_universal_axes(dJointID j, const Vec3& axis1, const Vec3& axis2) {
  dVector3 current2;
  dJointGetUniversalAxis2(j, current2);
  Vec3 t{axis2[1] * current2[2] - axis2[2] * current2[1],
         axis2[2] * current2[0] - axis2[0] * current2[2],
         axis2[0] * current2[1] - axis2[1] * current2[0]};
  const double n = std::sqrt(dot(t, t));
  if (n > 1e-6) {
    for (double& c : t)
      c /= n;
  } else {
    t = axis1;  // axis2 is already (anti)parallel to current2, axis1 is not
  }
  dJointSetUniversalAxis1(j, t[0], t[1], t[2]);
  dJointSetUniversalAxis2(j, axis2[0], axis2[1], axis2[2]);
  dJointSetUniversalAxis1(j, axis1[0], axis1[1], axis1[2]);
}

}  // namespace

World::World(const CompiledScenario& model) : model_(model) {
  const PhysicsModel& p = model.physics;
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, -p.gravity);
  // ERP and CFM are copied into joints when they are created: set them first.
  dWorldSetERP(world_, p.erp);
  dWorldSetCFM(world_, p.cfm);
  dWorldSetQuickStepNumIterations(world_, p.iterations);
  dWorldSetContactSurfaceLayer(world_, kSurfaceLayer);
  dWorldSetContactMaxCorrectingVel(world_, kMaxCorrectingVelocity);

  // A simple space: the hash space aborts the process on blown-up AABBs.
  space_ = dSimpleSpaceCreate(nullptr);
  contact_group_ = dJointGroupCreate(0);
  ground_ = dCreatePlane(space_, 0, 0, 1, 0);
  dGeomSetCategoryBits(ground_, kGroundBit);
  dGeomSetCollideBits(ground_, kRobotBit);
  dGeomSetData(ground_, nullptr);

  surface_.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
  surface_.mu = p.friction;
  surface_.soft_erp = p.contact_erp;
  surface_.soft_cfm = p.contact_cfm;
  contacts_.resize(static_cast<std::size_t>(p.max_contacts));
  touch_.assign(static_cast<std::size_t>(model.touch_sensors), 0);

  bodies_.reserve(model.bodies.size());
  geoms_.reserve(model.bodies.size());
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    const BodyModel& b = model.bodies[i];
    dBodyID body = dBodyCreate(world_);
    dMatrix3 r;
    dRSetIdentity(r);
    if (b.rotated) {
      dRFromZAxis(r, b.z_axis[0], b.z_axis[1], b.z_axis[2]);
      dBodySetRotation(body, r);
    }
    // The body's origin is its centre of mass (ODE requires it): the shape's
    // centre moved by mass_offset, turned into the world frame.
    const Vec3& o = b.mass_offset;
    const bool offset = o[0] != 0 || o[1] != 0 || o[2] != 0;
    dBodySetPosition(body, b.position[0] + r[0] * o[0] + r[1] * o[1] + r[2] * o[2],
                     b.position[1] + r[4] * o[0] + r[5] * o[1] + r[6] * o[2],
                     b.position[2] + r[8] * o[0] + r[9] * o[1] + r[10] * o[2]);
    dMass m;
    set_mass(&m, b, b.mass + (model.water.enabled ? model.water.bodies[i].added_mass : 0.0));
    dBodySetMass(body, &m);
    dGeomID geom = make_geom(space_, b);
    dGeomSetBody(geom, body);
    if (offset)
      dGeomSetOffsetPosition(geom, -o[0], -o[1], -o[2]);
    // Without self-collision the space drops robot-robot pairs before the
    // near callback; robot-ground pairs still match, unless the body has no
    // ground contact.
    const unsigned long robot = model.self_collision ? kRobotBit : 0;
    dGeomSetCategoryBits(geom, b.ground_contact ? kRobotBit : kGhostBit);
    dGeomSetCollideBits(geom, robot | (b.ground_contact ? kGroundBit : 0));
    // Geom data: body index + 1 (the ground's is 0).
    dGeomSetData(geom, reinterpret_cast<void*>(static_cast<std::intptr_t>(i + 1)));
    bodies_.push_back(body);
    geoms_.push_back(geom);
  }

  joints_.reserve(model.joints.size());
  for (const JointModel& jm : model.joints) {
    dBodyID parent = bodies_[static_cast<std::size_t>(jm.parent)];
    dBodyID child = bodies_[static_cast<std::size_t>(jm.child)];
    dJointID j = nullptr;
    if (jm.type == v1::Joint::UNIVERSAL) {
      j = dJointCreateUniversal(world_, nullptr);
      dJointAttach(j, parent, child);
      dJointSetUniversalAnchor(j, jm.anchor[0], jm.anchor[1], jm.anchor[2]);
      set_universal_axes(j, jm.axis1, jm.axis2);
      dJointSetUniversalParam(j, dParamLoStop, jm.lo[0] - kStopMargin);
      dJointSetUniversalParam(j, dParamHiStop, jm.hi[0] + kStopMargin);
      dJointSetUniversalParam(j, dParamLoStop2, jm.lo[1] - kStopMargin);
      dJointSetUniversalParam(j, dParamHiStop2, jm.hi[1] + kStopMargin);
      dJointSetUniversalParam(j, dParamFMax, jm.max_force);
      dJointSetUniversalParam(j, dParamFMax2, jm.max_force);
      dJointSetUniversalParam(j, dParamFudgeFactor, model.physics.stop_fudge);
      dJointSetUniversalParam(j, dParamFudgeFactor2, model.physics.stop_fudge);
    } else if (jm.type == v1::Joint::FIXED) {
      j = dJointCreateFixed(world_, nullptr);
      dJointAttach(j, parent, child);
      dJointSetFixed(j);
    } else {
      j = dJointCreateHinge(world_, nullptr);
      dJointAttach(j, parent, child);
      dJointSetHingeAnchor(j, jm.anchor[0], jm.anchor[1], jm.anchor[2]);
      dJointSetHingeAxis(j, jm.axis1[0], jm.axis1[1], jm.axis1[2]);
      // Continuous rotation: no stops. A passive hinge has no servo to
      // kick at a stop, so its stops are exactly its limits.
      const double margin = jm.passive ? 0.0 : kStopMargin;
      if (!jm.velocity) {
        dJointSetHingeParam(j, dParamLoStop, jm.lo[0] - margin);
        dJointSetHingeParam(j, dParamHiStop, jm.hi[0] + margin);
        dJointSetHingeParam(j, dParamFudgeFactor, model.physics.stop_fudge);
      }
      dJointSetHingeParam(j, dParamFMax, jm.max_force);  // passive: friction, speed 0
    }
    joints_.push_back(j);
  }
}

World::~World() {
  dJointGroupDestroy(contact_group_);
  dSpaceDestroy(space_);  // destroys its geoms
  dWorldDestroy(world_);  // destroys bodies and joints
}

Blowup World::find_blowup() const {
  const PhysicsModel& p = model_.physics;
  const double v2max = p.blowup_speed * p.blowup_speed;
  const double w2max = kBlowupAngularSpeed * kBlowupAngularSpeed;
  const double d2max = p.blowup_distance * p.blowup_distance;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const dReal* x = dBodyGetPosition(bodies_[i]);
    const dReal* v = dBodyGetLinearVel(bodies_[i]);
    const dReal* w = dBodyGetAngularVel(bodies_[i]);
    const double x2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    const double w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    const int b = static_cast<int>(i);
    // A NaN anywhere makes its sum NaN; an infinity makes it inf or NaN.
    if (!std::isfinite(x2) || !std::isfinite(v2) || !std::isfinite(w2)) {
      return {Blowup::NON_FINITE, b, 0.0};
    }
    if (v2 > v2max)
      return {Blowup::SPEED, b, std::sqrt(v2)};
    if (w2 > w2max)
      return {Blowup::ANGULAR_SPEED, b, std::sqrt(w2)};
    if (x2 > d2max)
      return {Blowup::DISTANCE, b, std::sqrt(x2)};
  }
  return {};
}

void World::read_angles(double* angles) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const JointModel& jm = model_.joints[i];
    double* a = angles + jm.first_axis;
    if (jm.type == v1::Joint::UNIVERSAL) {
      dJointGetUniversalAngles(joints_[i], &a[0], &a[1]);
    } else if (jm.type == v1::Joint::HINGE) {
      a[0] = dJointGetHingeAngle(joints_[i]);
    }
  }
}

void World::pose(const double* targets) {
  // Which bodies hang below each body, through any joint.
  std::vector<std::vector<int>> below(bodies_.size());
  for (const JointModel& jm : model_.joints)
    below[static_cast<std::size_t>(jm.parent)].push_back(jm.child);
  std::vector<int> subtree;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const JointModel& jm = model_.joints[i];
    if (jm.type != v1::Joint::HINGE || jm.axes == 0 || jm.passive || jm.velocity)
      continue;
    const double angle = std::clamp(targets[jm.first_axis], jm.lo[0], jm.hi[0]);
    if (angle == 0.0)
      continue;
    dVector3 anchor, axis;
    dJointGetHingeAnchor(joints_[i], anchor);
    dJointGetHingeAxis(joints_[i], axis);
    // ODE's hinge angle grows as the child turns backwards about the axis
    // (the parent forwards): turn the child by -angle.
    dQuaternion turn;
    dQFromAxisAndAngle(turn, axis[0], axis[1], axis[2], -angle);
    dMatrix3 r;
    dQtoR(turn, r);
    subtree.assign(1, jm.child);
    for (std::size_t k = 0; k < subtree.size(); ++k) {
      for (int next : below[static_cast<std::size_t>(subtree[k])])
        subtree.push_back(next);
    }
    for (int b : subtree) {
      dBodyID body = bodies_[static_cast<std::size_t>(b)];
      const dReal* p = dBodyGetPosition(body);
      const dVector3 d = {p[0] - anchor[0], p[1] - anchor[1], p[2] - anchor[2]};
      dVector3 turned_d;
      dMultiply0_331(turned_d, r, d);
      dBodySetPosition(body, anchor[0] + turned_d[0], anchor[1] + turned_d[1],
                       anchor[2] + turned_d[2]);
      dQuaternion turned;
      dQMultiply0(turned, turn, dBodyGetQuaternion(body));
      dBodySetQuaternion(body, turned);
    }
  }
}

void World::actuate(const double* targets, const double* angles) {
  const double gain = 1.0 / model_.control.control_period;  // 1/s
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const JointModel& jm = model_.joints[i];
    if (jm.axes == 0 || jm.passive)
      continue;
    const int k = jm.first_axis;
    if (jm.velocity) {  // the target is a speed within lo..hi
      dJointSetHingeParam(joints_[i], dParamVel, std::clamp(targets[k], jm.lo[0], jm.hi[0]));
      continue;
    }
    const double v1 = std::clamp(gain * (targets[k] - angles[k]), -jm.max_speed, jm.max_speed);
    if (jm.type == v1::Joint::UNIVERSAL) {
      const double v2 =
          std::clamp(gain * (targets[k + 1] - angles[k + 1]), -jm.max_speed, jm.max_speed);
      dJointSetUniversalParam(joints_[i], dParamVel, v1);
      dJointSetUniversalParam(joints_[i], dParamVel2, v2);
    } else {
      dJointSetHingeParam(joints_[i], dParamVel, v1);
    }
  }
}

void World::near_callback(void* data, dGeomID a, dGeomID b) {
  static_cast<World*>(data)->contact(a, b);
}

void World::contact(dGeomID a, dGeomID b) {
  dBodyID ba = dGeomGetBody(a);
  dBodyID bb = dGeomGetBody(b);
  // Bodies joined by a joint (hip and thigh) overlap by design.
  if (ba && bb && dAreConnectedExcluding(ba, bb, dJointTypeContact))
    return;
  const int n =
      dCollide(a, b, static_cast<int>(contacts_.size()), &contacts_[0].geom, sizeof(dContact));
  if (n <= 0)
    return;
  contact_count_ += n;
  const BodyModel* first = body_of(a);
  const BodyModel* second = body_of(b);
  // A body's own friction or physics.friction; against the ground, the
  // body's; between two bodies, the lower.
  auto own = [&](const BodyModel* m) { return m->friction >= 0 ? m->friction : surface_.mu; };
  const double mu = first == nullptr    ? own(second)
                    : second == nullptr ? own(first)
                                        : std::min(own(first), own(second));
  for (int i = 0; i < n; ++i) {
    dContact& c = contacts_[static_cast<std::size_t>(i)];
    c.surface = surface_;
    c.surface.mu = mu;
    dJointID joint = dJointCreateContact(world_, contact_group_, &c);
    dJointAttach(joint, ba, bb);
  }
  if (a == ground_ || b == ground_) {
    const BodyModel* touching = a == ground_ ? second : first;
    if (touching != nullptr && touching->touch_sensor >= 0)
      touch_[static_cast<std::size_t>(touching->touch_sensor)] = 1;
    if (recording_)
      note_ground_contacts(a == ground_ ? b : a, n);
  }
}

void World::record_ground_contacts() {
  recording_ = true;
  grounded_.assign(bodies_.size(), 0);
  // Each body has one geom, and a geom pair gives at most max_contacts points.
  ground_points_.reserve(bodies_.size() * contacts_.size() * 3);
}

void World::note_ground_contacts(dGeomID body_geom, int n) {
  const auto body = reinterpret_cast<std::intptr_t>(dGeomGetData(body_geom)) - 1;
  grounded_[static_cast<std::size_t>(body)] = 1;
  for (int i = 0; i < n; ++i) {
    const dReal* p = contacts_[static_cast<std::size_t>(i)].geom.pos;
    ground_points_.insert(ground_points_.end(), {p[0], p[1], p[2]});
  }
}

const BodyModel* World::body_of(dGeomID g) const {
  const auto index = reinterpret_cast<std::intptr_t>(dGeomGetData(g));
  return index > 0 ? &model_.bodies[static_cast<std::size_t>(index - 1)] : nullptr;
}

void World::collide() {
  std::fill(touch_.begin(), touch_.end(), std::uint8_t{0});
  if (recording_) {
    std::fill(grounded_.begin(), grounded_.end(), std::uint8_t{0});
    ground_points_.clear();
  }
  contact_count_ = 0;
  dSpaceCollide(space_, this, &World::near_callback);
}

void World::step() {
  const double dt = model_.control.timestep;
  if (model_.physics.quick) {
    dWorldQuickStep(world_, dt);
  } else {
    dWorldStep(world_, dt);
  }
  dJointGroupEmpty(contact_group_);
}

double World::joint_error() const {
  double worst = 0.0;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    dVector3 a;
    dVector3 b;
    if (model_.joints[i].type == v1::Joint::FIXED)
      continue;  // no anchor; its error shows in the bodies' relative pose
    if (model_.joints[i].type == v1::Joint::UNIVERSAL) {
      dJointGetUniversalAnchor(joints_[i], a);
      dJointGetUniversalAnchor2(joints_[i], b);
    } else {
      dJointGetHingeAnchor(joints_[i], a);
      dJointGetHingeAnchor2(joints_[i], b);
    }
    const double d2 = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                      (a[2] - b[2]) * (a[2] - b[2]);
    worst = std::max(worst, d2);
  }
  return std::sqrt(worst);
}

void World::apply_water(double t) {
  const WaterModel& w = model_.water;
  if (!w.enabled)
    return;
  const Vec3 flow = flow_velocity(w, t);
  const double dt = model_.control.timestep;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const BodyWater& bw = w.bodies[i];
    dBodyID body = bodies_[i];
    // kg held up: the added mass is inertia only, but ODE's gravity pulls on it.
    double lift = bw.added_mass;
    dReal box[6];  // AABB: min x, max x, min y, max y, min z, max z
    dGeomGetAABB(geoms_[i], box);
    if (box[4] >= w.surface) {  // in the air
      if (lift > 0.0)
        dBodyAddForce(body, 0, 0, w.gravity * lift);
      continue;
    }
    const bool submerged = box[5] <= w.surface;
    const double wet = submerged ? 1.0 : (w.surface - box[4]) / (box[5] - box[4]);
    if (w.buoyancy)
      lift += w.density * bw.volume * wet;  // the wet share of the volume
    if (lift > 0.0)
      dBodyAddForce(body, 0, 0, w.gravity * lift);
    const dReal* p = dBodyGetPosition(body);
    const dReal* r = dBodyGetRotation(body);  // row-major 3x4
    const dReal* v = dBodyGetLinearVel(body);
    const dReal* a = dBodyGetAngularVel(body);
    const double rel[3] = {v[0] - flow[0], v[1] - flow[1], v[2] - flow[2]};
    Vec6 u;  // body frame: R^T (v - flow), R^T w
    for (int c = 0; c < 3; ++c) {
      u[c] = r[c] * rel[0] + r[4 + c] * rel[1] + r[8 + c] * rel[2];
      u[3 + c] = r[c] * a[0] + r[4 + c] * a[1] + r[8 + c] * a[2];
    }
    Vec6 f;
    if (drag_wrench(w, bw, u, dt, submerged ? nullptr : r + 8, p[2], f)) {
      dBodyAddRelForce(body, f[0], f[1], f[2]);
      dBodyAddRelTorque(body, f[3], f[4], f[5]);
    }
  }
}

Vec3 World::centre_of_mass() const {
  Vec3 sum{};
  double mass = 0.0;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const dReal* x = dBodyGetPosition(bodies_[i]);
    const double m = model_.bodies[i].mass;
    for (int c = 0; c < 3; ++c)
      sum[static_cast<std::size_t>(c)] += m * x[c];
    mass += m;
  }
  return {sum[0] / mass, sum[1] / mass, sum[2] / mass};
}

Vec3 World::position(int body) const {
  const dReal* x = dBodyGetPosition(bodies_[static_cast<std::size_t>(body)]);
  return {x[0], x[1], x[2]};
}

void World::pose(int body, double* out) const {
  const dBodyID b = bodies_[static_cast<std::size_t>(body)];
  const dReal* x = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  for (int c = 0; c < 3; ++c)
    out[c] = x[c];
  for (int c = 0; c < 4; ++c)
    out[3 + c] = q[c];
}

double World::up(int body) const {
  // Row-major 3x4: the local z axis in world coordinates is column 2.
  const dReal* r = dBodyGetRotation(bodies_[static_cast<std::size_t>(body)]);
  return r[10];
}

}  // namespace sinew::worker
