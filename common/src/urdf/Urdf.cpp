#include "sinew/common/Urdf.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "sinew/common/Error.hpp"

namespace sinew {
namespace {

using Vec = std::array<double, 3>;

Vec vec(const urdf::Vector3& v) {
  return {v.x, v.y, v.z};
}

struct Frame {
  Vec position{0, 0, 0};
  urdf::Rotation rotation;  // identity
  Vec apply(const Vec& local) const {
    const urdf::Vector3 r = rotation * urdf::Vector3(local[0], local[1], local[2]);
    return {position[0] + r.x, position[1] + r.y, position[2] + r.z};
  }
  Vec turn(const Vec& local) const {
    return vec(rotation * urdf::Vector3(local[0], local[1], local[2]));
  }
  Frame then(const urdf::Pose& pose) const {
    Frame f;
    f.position = apply(vec(pose.position));
    f.rotation = rotation * pose.rotation;
    return f;
  }
};

v1::Vec3 to_proto(const Vec& v) {
  v1::Vec3 out;
  out.set_x(v[0]);
  out.set_y(v[1]);
  out.set_z(v[2]);
  return out;
}

double dot(const Vec& a, const Vec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Vec normalised(const Vec& v) {
  const double n = std::sqrt(dot(v, v));
  return {v[0] / n, v[1] / n, v[2] / n};
}

// A unit vector along +-x, +-y or +-z: its axis (0, 1, 2), or -1.
int axis_of(const Vec& v) {
  constexpr double kTol = 1e-9;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(std::abs(v[i]) - 1.0) < kTol && std::abs(v[(i + 1) % 3]) < kTol &&
        std::abs(v[(i + 2) % 3]) < kTol)
      return i;
  }
  return -1;
}

// urdfdom's parse errors, which it logs through console_bridge, kept for the
// exception instead of printed.
class Capture : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_.empty())
      first_ = text;
  }
  const std::string& first() const { return first_; }

 private:
  std::string first_;
};

class Converter {
 public:
  Converter(const urdf::ModelInterface& model, std::string where, const UrdfOptions& options)
      : model_(model), where_(std::move(where)), options_(options) {}

  v1::RobotDescription convert() {
    const urdf::LinkConstSharedPtr root = model_.getRoot();
    if (!root)
      fail("the robot has no root link");
    if (!root->collision)
      fail("link " + root->name +
           " (the root): no collision shape (a body needs a box, "
           "cylinder or sphere)");
    robot_.set_torso(root->name);
    robot_.set_self_collision(options_.self_collision);
    visit(*root, Frame{});
    if (!options_.on_ground)
      return robot_;
    // The lowest point of the robot on the ground.
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& b : robot_.bodies())
      lowest = std::min(lowest, lowest_point(b));
    for (auto& b : *robot_.mutable_bodies())
      b.mutable_position()->set_z(b.position().z() - lowest);
    for (auto& j : *robot_.mutable_joints())
      j.mutable_anchor()->set_z(j.anchor().z() - lowest);
    return robot_;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw ConfigError(where_ + ": " + what); }

  static double lowest_point(const v1::Body& b) {
    const double z = b.position().z();
    switch (b.shape()) {
      case v1::Body::SPHERE:
        return z - b.size().x();
      case v1::Body::CAPSULE: {
        const Vec d = b.has_z_axis() ? normalised({b.z_axis().x(), b.z_axis().y(), b.z_axis().z()})
                                     : Vec{0, 0, 1};
        return z - std::abs(d[2]) * b.size().z() / 2 - b.size().x();
      }
      default:
        return z - b.size().z() / 2;
    }
  }

  // The body of a link whose frame in the world is `frame`.
  void add_body(const urdf::Link& link, const Frame& frame) {
    if (link.collision_array.size() > 1)
      fail("link " + link.name + ": " + std::to_string(link.collision_array.size()) +
           " collision shapes; a body has one");
    if (!link.inertial || !(link.inertial->mass > 0))
      fail("link " + link.name + ": no <inertial> with a positive <mass>");
    const urdf::Collision& c = *link.collision;
    const Frame shape = frame.then(c.origin);
    v1::Body& b = *robot_.add_bodies();
    b.set_name(link.name);
    b.set_mass(link.inertial->mass);
    *b.mutable_position() = to_proto(shape.position);
    b.set_touch_sensor(link.child_joints.empty());  // the ends of the limbs: feet
    const Vec z = shape.turn({0, 0, 1});
    const Vec offset = [&] {
      const Vec p = frame.then(link.inertial->origin).position;
      return Vec{p[0] - shape.position[0], p[1] - shape.position[1], p[2] - shape.position[2]};
    }();
    switch (c.geometry->type) {
      case urdf::Geometry::BOX: {
        // Bodies are aligned with the world (but for a capsule's axis): a
        // box turned by quarter turns is the same box with its sides swapped.
        const auto& box = static_cast<const urdf::Box&>(*c.geometry);
        const Vec dim = vec(box.dim);
        Vec size{0, 0, 0};
        for (int i = 0; i < 3; ++i) {
          Vec e{0, 0, 0};
          e[i] = 1;
          const int a = axis_of(shape.turn(e));
          if (a < 0)
            fail("link " + link.name +
                 ": its box is turned other than by quarter turns; "
                 "Sinew's boxes are aligned with the world");
          size[a] = dim[i];
        }
        b.set_shape(v1::Body::BOX);
        *b.mutable_size() = to_proto(size);
        if (dot(offset, offset) > 0)
          *b.mutable_mass_offset() = to_proto(offset);
        break;
      }
      case urdf::Geometry::SPHERE: {
        b.set_shape(v1::Body::SPHERE);
        b.mutable_size()->set_x(static_cast<const urdf::Sphere&>(*c.geometry).radius);
        if (dot(offset, offset) > 0)
          *b.mutable_mass_offset() = to_proto(offset);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        // A capsule of the cylinder's radius and overall length.
        const auto& cyl = static_cast<const urdf::Cylinder&>(*c.geometry);
        if (!(cyl.length > 2 * cyl.radius))
          fail("link " + link.name + ": its cylinder is no longer than its diameter; it becomes " +
               "a capsule of the same overall length, which needs length > 2 x radius");
        b.set_shape(v1::Body::CAPSULE);
        b.mutable_size()->set_x(cyl.radius);
        b.mutable_size()->set_z(cyl.length - 2 * cyl.radius);
        if (axis_of(z) != 2 || z[2] < 0)
          *b.mutable_z_axis() = to_proto(z);
        const double along = dot(offset, z);
        const Vec across{offset[0] - along * z[0], offset[1] - along * z[1],
                         offset[2] - along * z[2]};
        if (dot(across, across) > 1e-18)
          fail("link " + link.name + ": its centre of mass is off its cylinder's axis");
        if (along != 0)
          b.mutable_mass_offset()->set_z(along);
        break;
      }
      default:
        fail("link " + link.name + ": a mesh collision shape; only box, cylinder and sphere " +
             "map to a body");
    }
  }

  void check_limits(const urdf::Joint& j) const {
    if (!j.limits)
      fail("joint " + j.name + ": no <limit> (effort and velocity give max_force and max_speed)");
    if (!(j.limits->effort > 0) || !(j.limits->velocity > 0))
      fail("joint " + j.name + ": its <limit> needs a positive effort and velocity");
    if (j.type == urdf::Joint::REVOLUTE) {
      const double bound = std::numbers::pi - 0.05;
      if (!(j.limits->lower < j.limits->upper) || j.limits->lower < -bound ||
          j.limits->upper > bound)
        fail("joint " + j.name + ": its limits must satisfy -(pi - 0.05) <= lower < upper <= " +
             "pi - 0.05 rad (Sinew's hard stops sit 0.05 rad beyond them)");
    }
  }

  // A link that only joins two revolute joints at one point: the middle of a
  // universal joint.
  static bool is_universal_middle(const urdf::Link& link) {
    if (link.collision || link.child_joints.size() != 1 || !link.parent_joint)
      return false;
    const urdf::Joint& in = *link.parent_joint;
    const urdf::Joint& out = *link.child_joints.front();
    const auto& p = out.parent_to_joint_origin_transform.position;
    return in.type == urdf::Joint::REVOLUTE && out.type == urdf::Joint::REVOLUTE &&
           std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z) < 1e-9;
  }

  void visit(const urdf::Link& link, const Frame& frame) {
    add_body(link, frame);
    for (const urdf::JointSharedPtr& jp : link.child_joints) {
      const urdf::Joint& j = *jp;
      const Frame at = frame.then(j.parent_to_joint_origin_transform);
      const urdf::LinkConstSharedPtr child = model_.getLink(j.child_link_name);
      v1::Joint& out = *robot_.add_joints();
      out.set_name(j.name);
      out.set_parent(link.name);
      *out.mutable_anchor() = to_proto(at.position);
      switch (j.type) {
        case urdf::Joint::FIXED:
          out.set_type(v1::Joint::FIXED);
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
          check_limits(j);
          out.set_type(v1::Joint::HINGE);
          *out.mutable_axis1() = to_proto(normalised(at.turn(vec(j.axis))));
          out.set_max_force(j.limits->effort);
          out.set_max_speed(j.limits->velocity);
          if (j.type == urdf::Joint::REVOLUTE) {
            out.set_lo1(j.limits->lower);
            out.set_hi1(j.limits->upper);
          } else {
            out.set_drive(v1::Joint::VELOCITY);
          }
          break;
        default:
          fail("joint " + j.name + ": a " + type_name(j.type) +
               " joint; only revolute, continuous and fixed joints map to Sinew's");
      }
      if (!child->collision && is_universal_middle(*child)) {
        const urdf::Joint& second = *child->child_joints.front();
        check_limits(second);
        if (second.limits->effort != j.limits->effort ||
            second.limits->velocity != j.limits->velocity)
          fail("joints " + j.name + " and " + second.name + ": one universal joint, so one " +
               "effort and one velocity");
        const Frame middle = at;  // the middle link's frame is the first joint's
        const Frame at2 = middle.then(second.parent_to_joint_origin_transform);
        out.set_name(j.name + "+" + second.name);
        out.set_type(v1::Joint::UNIVERSAL);
        *out.mutable_axis2() = to_proto(normalised(at2.turn(vec(second.axis))));
        out.set_lo2(second.limits->lower);
        out.set_hi2(second.limits->upper);
        out.set_child(second.child_link_name);
        visit(*model_.getLink(second.child_link_name), at2);
        continue;
      }
      if (!child->collision)
        fail("link " + child->name + ": no collision shape (a body needs a box, cylinder or " +
             "sphere; a link without one may only join two revolute joints at one point, a " +
             "universal joint)");
      out.set_child(child->name);
      visit(*child, at);
    }
  }

  static std::string type_name(int type) {
    switch (type) {
      case urdf::Joint::PRISMATIC:
        return "prismatic";
      case urdf::Joint::FLOATING:
        return "floating";
      case urdf::Joint::PLANAR:
        return "planar";
      default:
        return "unknown";
    }
  }

  const urdf::ModelInterface& model_;
  std::string where_;
  UrdfOptions options_;
  v1::RobotDescription robot_;
};

}  // namespace

v1::RobotDescription robot_from_urdf(const std::filesystem::path& file,
                                     const UrdfOptions& options) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw ConfigError(file.string() + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  Capture capture;
  console_bridge::useOutputHandler(&capture);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw ConfigError(file.string() + ": not a URDF robot" +
                      (capture.first().empty() ? std::string() : ": " + capture.first()));
  }
  return Converter(*model, file.string(), options).convert();
}

}  // namespace sinew
