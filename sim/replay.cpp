#include "sim/replay.h"

#include <cmath>
#include <dart/collision/dart/DARTCollisionDetector.hpp>
#include <dart/constraint/ConstraintSolver.hpp>
#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/BoxShape.hpp>
#include <dart/dynamics/PrismaticJoint.hpp>
#include <dart/dynamics/RevoluteJoint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/dynamics/SphereShape.hpp>
#include <dart/dynamics/WeldJoint.hpp>
#include <dart/simulation/World.hpp>
#include <limits>
#include <memory>

#include "common/error.h"

namespace footholds::sim {
namespace {

using capture::Point2;
using capture::State;
using Eigen::Vector3d;

constexpr double kLightMass = 1e-3;     // [kg] the foot's and the leg's bodies: weightless,
constexpr double kLightInertia = 1e-9;  // [kg m^2] nearly massless (DART needs a mass)
constexpr double kUnboundedFriction = 100.0;
// [m] each segment's box below it: thin, so that no box reaches out from under its segment
// (a riser's box extends into its step, a tread's past its ends by depth x its slope's sine).
constexpr double kBoxDepth = 0.01;
constexpr double kBoxWidth = 1.0;    // [m] across the push plane
constexpr double kSlipAbort = 0.05;  // [m] a slide this long ends the replay

void requireFinite(double v, const char* what) {
  if (!std::isfinite(v))
    throw Error(ErrorKind::kUsage, std::string("replay: ") + what + " is not finite");
}

/// The unit normal (pointing out of the ground) of the segment p -> q, for polylines in
/// increasing x: the left side of the direction.
Point2 normalOf(Point2 p, Point2 q) {
  const double dx = q.x - p.x, dz = q.z - p.z, n = std::hypot(dx, dz);
  return {-dz / n, dx / n};
}

/// The normal of the ground under a point: its nearest non-vertical segment's (up if none).
Point2 groundNormal(const capture::Terrain& terrain, Point2 at) {
  double best = std::numeric_limits<double>::infinity();
  Point2 normal{0.0, 1.0};
  for (const capture::Polyline& line : terrain)
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const Point2 p = line[i], q = line[i + 1];
      const double dx = q.x - p.x, dz = q.z - p.z, l2 = dx * dx + dz * dz;
      if (l2 <= 0.0 || std::fabs(dx) <= 1e-12) continue;
      const double u = std::clamp(((at.x - p.x) * dx + (at.z - p.z) * dz) / l2, 0.0, 1.0);
      const double d = std::hypot(at.x - (p.x + u * dx), at.z - (p.z + u * dz));
      if (d < best) {
        best = d;
        normal = normalOf(p, q);
      }
    }
  return normal;
}

dart::dynamics::SkeletonPtr terrainSkeleton(const capture::Terrain& terrain, double mu) {
  using namespace dart::dynamics;
  SkeletonPtr ground = Skeleton::create("terrain");
  BodyNode* body = ground->createJointAndBodyNodePair<WeldJoint>().second;
  for (const capture::Polyline& line : terrain)
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const Point2 p = line[i], q = line[i + 1];
      const double length = std::hypot(q.x - p.x, q.z - p.z);
      if (!(length > 1e-9)) continue;
      const Point2 n = normalOf(p, q);
      auto box = std::make_shared<BoxShape>(Vector3d(length, kBoxWidth, kBoxDepth));
      ShapeNode* node = body->createShapeNodeWith<CollisionAspect, DynamicsAspect>(box);
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      // Rotation about +y by beta takes the box's x axis to (cos beta, 0, -sin beta).
      const double beta = std::atan2(-(q.z - p.z), q.x - p.x);
      pose.linear() = Eigen::AngleAxisd(beta, Vector3d::UnitY()).toRotationMatrix();
      pose.translation() = Vector3d((p.x + q.x) / 2 - n.x * kBoxDepth / 2, 0.0,
                                    (p.z + q.z) / 2 - n.z * kBoxDepth / 2);
      node->setRelativeTransform(pose);
      node->getDynamicsAspect()->setFrictionCoeff(mu);
      node->getDynamicsAspect()->setRestitutionCoeff(0.0);
    }
  ground->setMobile(false);
  return ground;
}

/// The robot: foot carriage (x) -> foot (z, the sphere) -> leg (revolute about y at the
/// contact point) -> CoM (prismatic along the leg).
struct Robot {
  dart::dynamics::SkeletonPtr skeleton;
  dart::dynamics::PrismaticJoint *foot_x = nullptr, *foot_z = nullptr, *leg = nullptr;
  dart::dynamics::RevoluteJoint* hinge = nullptr;
  dart::dynamics::BodyNode *foot = nullptr, *com = nullptr;
  double radius = 0.0, mass = 0.0;

  Robot(double mass_kg, double foot_radius, double mu) : radius(foot_radius), mass(mass_kg) {
    using namespace dart::dynamics;
    skeleton = Skeleton::create("robot");
    auto light = [](const std::string& name) {
      BodyNode::Properties p;
      p.mName = name;
      p.mInertia =
          Inertia(kLightMass, Vector3d::Zero(), kLightInertia * Eigen::Matrix3d::Identity());
      return p;
    };
    PrismaticJoint::Properties jx;
    jx.mName = "foot_x";
    jx.mAxis = Vector3d::UnitX();
    auto px = skeleton->createJointAndBodyNodePair<PrismaticJoint>(nullptr, jx, light("carriage"));
    PrismaticJoint::Properties jz;
    jz.mName = "foot_z";
    jz.mAxis = Vector3d::UnitZ();
    auto pz = skeleton->createJointAndBodyNodePair<PrismaticJoint>(px.second, jz, light("foot"));
    RevoluteJoint::Properties jh;
    jh.mName = "hinge";
    jh.mAxis = Vector3d::UnitY();
    auto rh = skeleton->createJointAndBodyNodePair<RevoluteJoint>(pz.second, jh, light("leg"));
    PrismaticJoint::Properties jl;
    jl.mName = "leg";
    jl.mAxis = Vector3d::UnitZ();
    BodyNode::Properties pc;
    pc.mName = "com";
    pc.mInertia = Inertia(mass_kg, Vector3d::Zero(), kLightInertia * Eigen::Matrix3d::Identity());
    auto pl = skeleton->createJointAndBodyNodePair<PrismaticJoint>(rh.second, jl, pc);
    foot_x = px.first;
    foot_z = pz.first;
    hinge = rh.first;
    leg = pl.first;
    foot = pz.second;
    com = pl.second;
    for (BodyNode* b : {px.second, pz.second, rh.second}) b->setGravityMode(false);
    ShapeNode* ball = foot->createShapeNodeWith<CollisionAspect, DynamicsAspect>(
        std::make_shared<SphereShape>(foot_radius));
    ball->getDynamicsAspect()->setFrictionCoeff(mu);
    ball->getDynamicsAspect()->setRestitutionCoeff(0.0);
    for (Joint* j :
         {static_cast<Joint*>(foot_x), static_cast<Joint*>(foot_z), static_cast<Joint*>(hinge)})
      j->setActuatorType(Joint::PASSIVE);
  }

  /// Stands the foot's contact point at `at` on ground of normal `n`, the CoM at `s`; the
  /// velocity along the leg is kept unless `rigid` (then dropped), the foot at rest.
  void place(Point2 at, Point2 n, const State& s, bool rigid) {
    // The hinge sits at the contact point: radius inside the sphere along -n, a hair (1e-6 m)
    // into the ground so that the contact exists from the first step.
    constexpr double kPress = 1e-6;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Vector3d(-n.x * radius, 0.0, -n.z * radius);
    hinge->setTransformFromParentBodyNode(t);
    foot_x->setPosition(0, at.x + n.x * (radius - kPress));
    foot_z->setPosition(0, at.z + n.z * (radius - kPress));
    foot_x->setVelocity(0, 0.0);
    foot_z->setVelocity(0, 0.0);
    const Point2 pivot{at.x - n.x * kPress, at.z - n.z * kPress};
    const double rx = s.x - pivot.x, rz = s.z - pivot.z, length = std::hypot(rx, rz);
    const double phi = std::atan2(rx, rz);
    const double er_x = std::sin(phi), er_z = std::cos(phi);
    hinge->setPosition(0, phi);
    leg->setPosition(0, length);
    hinge->setVelocity(0, (s.vx * er_z - s.vz * er_x) / length);
    leg->setVelocity(0, rigid ? 0.0 : s.vx * er_x + s.vz * er_z);
  }

  [[nodiscard]] Point2 pivot() const {
    const Vector3d p =
        foot->getWorldTransform() * hinge->getTransformFromParentBodyNode().translation();
    return {p.x(), p.z()};
  }
  [[nodiscard]] State state() const {
    const Vector3d p = com->getWorldTransform().translation();
    const Vector3d v = com->getLinearVelocity();
    return {p.x(), p.z(), v.x(), v.z()};
  }
};

/// The NIP law's leg force (eq. (3)) for the CoM path z(x) = z0 + b (x - x0) + a (x - x0)^2
/// about the foot `base`, from the CoM's state `s`: m L (g + 2 a xd^2) / h.
double nipForce(double m, double g, const State& s, Point2 base, double x0, double a, double b) {
  const double slope = 2.0 * a * (s.x - x0) + b;
  const double h = (s.z - base.z) - (s.x - base.x) * slope;
  const double length = std::hypot(s.x - base.x, s.z - base.z);
  if (!(h > 1e-9)) return 0.0;  // the rod-tangency singularity: the law gives out
  return m * length * (g + 2.0 * a * s.vx * s.vx) / h;
}

/// The rigid leg's force (pendulum): what a rod of length `hold` from the foot `base` pulls or
/// pushes on a point mass in state `s`, m (g cos theta - v_t^2 / L), plus a stiff spring and
/// damper (100 rad/s, critically damped) that holds the length against the integrator's drift.
/// Negative when the rod would have to pull: the light foot then lifts off.
double rodForce(double m, double g, const State& s, Point2 base, double length, double rate,
                double hold) {
  const double rx = s.x - base.x, rz = s.z - base.z, l = std::hypot(rx, rz);
  const double vt = (s.vx * rz - s.vz * rx) / l;
  constexpr double kStiffness = 1e4, kDamping = 200.0;
  return m * (g * rz / l - vt * vt / l + kStiffness * (hold - length) - kDamping * rate);
}

}  // namespace

const char* engineName() { return "DART " DART_VERSION; }

void Options::validate() const {
  auto positive = [](double v, double hi, const char* what) {
    if (!(std::isfinite(v) && v > 0.0 && v <= hi))
      throw Error(ErrorKind::kUsage, std::string("replay: ") + what + " is out of range");
  };
  positive(mass, 1e6, "the mass");
  positive(foot_radius, 0.1, "the foot radius");
  if (!(std::isfinite(time_step) && time_step >= 1e-6 && time_step <= 1e-2))
    throw Error(ErrorKind::kUsage, "replay: the time step must be in [1e-6, 0.01] s");
  positive(max_time, 60.0, "max_time");
  positive(rest_speed, 1e3, "rest_speed");
  positive(rest_distance, 1e3, "rest_distance");
  positive(max_slip, 1e3, "max_slip");
  positive(lift_off, 1e3, "lift_off");
  positive(film_period, 60.0, "film_period");
}

Result replay(const capture::Terrain& terrain, double g, std::optional<double> friction,
              const Step& step, const Options& options) {
  for (double v : {step.push.x, step.push.z, step.push.vx, step.push.vz, step.foothold.x,
                   step.foothold.z, step.a, step.b, step.touchdown.x, step.touchdown.z,
                   step.touchdown.vx, step.touchdown.vz, g})
    requireFinite(v, "the step");
  if (step.swing) {
    requireFinite(step.swing_time, "the swing time");
    requireFinite(step.stance.x, "the stance foot");
    requireFinite(step.stance.z, "the stance foot");
    if (!(step.push.z > step.stance.z))
      throw Error(ErrorKind::kUsage, "replay: the CoM is not above the stance foot");
  }
  for (const Step::Between& b : step.between) {
    requireFinite(b.foothold.x, "a step between");
    requireFinite(b.foothold.z, "a step between");
    requireFinite(b.swing_time, "a step between's swing time");
    if (!step.swing) throw Error(ErrorKind::kUsage, "replay: steps between need a swing");
  }
  options.validate();
  const double mu = friction ? *friction : kUnboundedFriction;
  const double dt = options.time_step;

  auto world = dart::simulation::World::create("footholds verify");
  world->setGravity(Vector3d(0.0, 0.0, -g));
  world->setTimeStep(dt);
  world->getConstraintSolver()->setCollisionDetector(
      dart::collision::DARTCollisionDetector::create());
  world->addSkeleton(terrainSkeleton(terrain, mu));
  Robot robot(options.mass, options.foot_radius, mu);
  world->addSkeleton(robot.skeleton);

  Result r;
  auto least = [](std::optional<double>& m, double f) { m = m ? std::min(*m, f) : f; };
  double t = 0.0, next_frame = 0.0;
  Point2 anchor;  // where the foot in contact stands
  Point2 normal;
  bool swing = step.swing;
  double rigid_length = 0.0;  // pendulum: the stance leg's length, held
  auto record = [&](bool force) {
    if (!force && t + 1e-12 < next_frame) return;
    r.film.push_back({t, {robot.state().x, robot.state().z}, robot.pivot(), swing});
    next_frame = t + options.film_period;
  };
  // One engine step of length h; returns the leg force along the leg per unit weight.
  auto advance = [&](double h) {
    const State before = robot.state();
    if (robot.leg->getActuatorType() == dart::dynamics::Joint::FORCE) {
      double f = 0.0;
      if (swing && rigid_length > 0.0)
        f = rodForce(robot.mass, g, before, robot.pivot(), robot.leg->getPosition(0),
                     robot.leg->getVelocity(0), rigid_length);
      else if (swing)  // lip: the height kept, z'' = 0
        f = nipForce(robot.mass, g, before, robot.pivot(), 0.0, 0.0, 0.0);
      else
        f = nipForce(robot.mass, g, before, robot.pivot(), step.touchdown.x, step.a, step.b);
      robot.leg->setForce(0, f);
    }
    if (h != dt) world->setTimeStep(h);
    world->step();
    if (h != dt) world->setTimeStep(dt);
    t += h;
    const State after = robot.state();
    const Point2 foot = robot.pivot();
    const double fx = (after.vx - before.vx) / h, fz = (after.vz - before.vz) / h + g;
    const double rx = after.x - foot.x, rz = after.z - foot.z, l = std::hypot(rx, rz);
    return (fx * rx + fz * rz) / (l * g);
  };
  // How the foot in contact has moved from where it stood: along the ground, off it.
  auto slipAndLift = [&](double* slip, double* lift) {
    const Point2 p = robot.pivot();
    const double dx = p.x - anchor.x, dz = p.z - anchor.z;
    *lift = dx * normal.x + dz * normal.z;
    *slip = std::fabs(dx * normal.z - dz * normal.x);
  };
  auto finish = [&](const char* outcome) {
    const State s = robot.state();
    r.outcome = outcome;
    r.time = t;
    r.distance = std::fabs(s.x - step.foothold.x);
    r.speed = std::hypot(s.vx, s.vz);
    r.captured = r.outcome == "rest";
    record(true);
    return r;
  };

  // The swing about a stance foot from the CoM's state `from` for time T: false when it ended
  // the replay (the outcome set by finish).
  const char* ended = nullptr;
  auto swingAbout = [&](Point2 stance, State start, double T) {
    normal = groundNormal(terrain, stance);
    const bool rigid = step.model == capture::SwingModel::kPendulum;
    if (!rigid) start.vz = 0.0;  // lip: the vertical velocity is dropped
    robot.place(stance, normal, start, rigid);
    robot.leg->setActuatorType(dart::dynamics::Joint::FORCE);
    rigid_length = rigid ? robot.leg->getPosition(0) : 0.0;
    anchor = robot.pivot();
    record(true);
    const long n = static_cast<long>(std::floor(T / dt + 1e-9));
    const double rest = T - static_cast<double>(n) * dt;
    for (long i = 0; i <= n; ++i) {
      const double h = i < n ? dt : rest;
      if (h <= 1e-12) break;
      const double f = advance(h);
      least(r.min_stance_force_g, f);
      double slip = 0.0, lift = 0.0;
      slipAndLift(&slip, &lift);
      r.stance_slip = std::max(r.stance_slip, slip);
      r.max_slip = std::max(r.max_slip, slip);
      if (lift > options.lift_off) return (ended = "stance_lifted_off"), false;
      if (slip > kSlipAbort) return (ended = "stance_slipped"), false;
      if (robot.state().z <= robot.pivot().z + 0.05) return (ended = "fell"), false;
      record(false);
    }
    r.touchdown = robot.state();
    return true;
  };
  if (step.swing) {
    if (!swingAbout(step.stance, step.push, step.swing_time)) return finish(ended);
    // A plan's steps between: each foothold a stance foot in turn.
    for (const Step::Between& b : step.between) {
      if (!(r.touchdown->z > b.foothold.z + 0.05)) return finish("fell");
      if (!swingAbout(b.foothold, *r.touchdown, b.swing_time)) return finish(ended);
      r.touchdowns.push_back(*r.touchdown);
    }
  }
  // The step's foot lands: the CoM's state (position and velocity) as it is.
  const State landing = r.touchdown ? *r.touchdown : step.push;
  swing = false;
  normal = step.foothold_normal ? *step.foothold_normal : groundNormal(terrain, step.foothold);
  robot.leg->setActuatorType(dart::dynamics::Joint::FORCE);
  robot.place(step.foothold, normal, landing, false);
  anchor = robot.pivot();
  record(true);
  // Forward: the way the CoM moves at touchdown (the capture path's, in the core).
  const double ahead = step.touchdown.vx != 0.0       ? (step.touchdown.vx > 0.0 ? 1.0 : -1.0)
                       : step.foothold.x >= landing.x ? 1.0
                                                      : -1.0;
  const double t_end = t + options.max_time;
  while (t < t_end) {
    const double f = advance(dt);
    least(r.min_leg_force_g, f);
    double slip = 0.0, lift = 0.0;
    slipAndLift(&slip, &lift);
    r.step_slip = std::max(r.step_slip, slip);
    r.max_slip = std::max(r.max_slip, slip);
    const State s = robot.state();
    const double along = ahead * (s.x - step.foothold.x);  // < 0 short of the foothold
    const double forward = ahead * s.vx;
    if (lift > options.lift_off) return finish("lifted_off");
    if (slip > kSlipAbort) return finish("slipped");
    if (s.z <= robot.pivot().z + 0.05) return finish("fell");
    if (std::fabs(along) < options.rest_distance && std::hypot(s.vx, s.vz) < options.rest_speed)
      return finish(r.step_slip > options.max_slip     ? "slipped"
                    : r.stance_slip > options.max_slip ? "stance_slipped"
                                                       : "rest");
    if (along > options.rest_distance && forward > 0.0) return finish("overshot");
    if (along < -options.rest_distance && forward < 0.0) return finish("fell_back");
    record(false);
  }
  return finish("timeout");
}

}  // namespace footholds::sim
