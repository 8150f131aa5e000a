#include "tandem/tasks/schema_pieces.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

ParamBinding<WorldConfig> world_binding(const WorldConfig& defaults, bool bullet) {
  ParamBinding<WorldConfig> b;
  b.real("physics.dt_s", &WorldConfig::physics_dt_s, defaults.physics_dt_s, {0.0, 0.1, true, false},
         "s", bullet ? "fixed physics step of the Bullet world" : "integration step of the plant");
  if (bullet) {
    b.integer("physics.solver_iterations", &WorldConfig::solver_iterations,
              defaults.solver_iterations, ParamRange::closed(1, 1000),
              "constraint solver iterations per physics step");
  }
  b.real("control.rate_hz", &WorldConfig::control_rate_hz, defaults.control_rate_hz,
         {0.0, 1e6, true, false}, "Hz",
         "control rate; a whole number of physics steps per control tick");
  if (bullet) {
    b.real("record.rate_hz", &WorldConfig::record_rate_hz, defaults.record_rate_hz,
           {0.0, 1e4, true, false}, "Hz", "frames per second of the scene recording (--record)");
    b.flag("record.contacts", &WorldConfig::record_contacts, defaults.record_contacts,
           "the scene recording keeps contact points and forces");
  }
  return b;
}

EpisodeClock WorldConfig::periodic_clock(double frequency_hz, int periods,
                                         std::string_view what) const {
  EpisodeClock c = clock();
  const double period_s = 1.0 / frequency_hz;
  const int samples_per_period = static_cast<int>(std::lround(period_s / c.control_dt_s()));
  if (samples_per_period < 3) {
    throw InputError("'control.rate_hz' must give at least 3 ticks per " + std::string(what) +
                     ", got " + format_double(control_rate_hz));
  }
  c.ticks = static_cast<std::int64_t>(periods) * samples_per_period;
  c.ticks_per_window = samples_per_period;
  return c;
}

void ImpedanceConfig::apply(ArmCommand& command) const {
  command.stiffness_n_per_m = {stiffness_xy_n_per_m, stiffness_xy_n_per_m, stiffness_z_n_per_m};
  command.stiffness_nm_per_rad.setConstant(stiffness_nm_per_rad);
  command.damping_ns_per_m.setConstant(damping_ns_per_m);
  command.damping_nms_per_rad.setConstant(damping_nms_per_rad);
  command.nullspace_stiffness_nm_per_rad = nullspace_nm_per_rad;
}

ParamBinding<ImpedanceConfig> impedance_binding(const std::string& prefix,
                                                const ImpedanceConfig& d) {
  const ParamRange non_negative = ParamRange::non_negative();
  ParamBinding<ImpedanceConfig> b;
  b.real(prefix + ".stiffness_xy_n_per_m", &ImpedanceConfig::stiffness_xy_n_per_m,
         d.stiffness_xy_n_per_m, non_negative, "N/m", "TCP stiffness along x and y of W");
  b.real(prefix + ".stiffness_z_n_per_m", &ImpedanceConfig::stiffness_z_n_per_m,
         d.stiffness_z_n_per_m, non_negative, "N/m", "TCP stiffness along z of W");
  b.real(prefix + ".stiffness_nm_per_rad", &ImpedanceConfig::stiffness_nm_per_rad,
         d.stiffness_nm_per_rad, non_negative, "N m/rad", "TCP rotational stiffness");
  b.real(prefix + ".damping_ns_per_m", &ImpedanceConfig::damping_ns_per_m, d.damping_ns_per_m,
         non_negative, "N s/m", "TCP translational damping");
  b.real(prefix + ".damping_nms_per_rad", &ImpedanceConfig::damping_nms_per_rad,
         d.damping_nms_per_rad, non_negative, "N m s/rad", "TCP rotational damping");
  b.real(prefix + ".nullspace_nm_per_rad", &ImpedanceConfig::nullspace_nm_per_rad,
         d.nullspace_nm_per_rad, non_negative, "N m/rad",
         "null-space posture stiffness per joint towards the arm's start posture (a redundant "
         "Bullet arm; moves no TCP wrench; 0: none)");
  return b;
}

ParamBinding<FtNoiseParams> ft_noise_binding(const std::string& prefix) {
  const ParamRange non_negative = ParamRange::non_negative();
  ParamBinding<FtNoiseParams> b;
  b.real(prefix + ".force_std_n", &FtNoiseParams::force_noise_std_n, 0.0, non_negative, "N",
         "white Gaussian noise per force axis of the wrist sensor");
  b.real(prefix + ".torque_std_nm", &FtNoiseParams::torque_noise_std_n_m, 0.0, non_negative, "N m",
         "white Gaussian noise per torque axis of the wrist sensor");
  b.real(prefix + ".dropout", &FtNoiseParams::dropout_probability, 0.0, {0.0, 1.0, false, true}, "",
         "probability that a reading is lost (the last one repeats)");
  return b;
}

ParamBinding<PeerChannelParams> channel_binding(double latency_s, double drop_rate) {
  ParamBinding<PeerChannelParams> b;
  b.real("channel.latency_s", &PeerChannelParams::latency_s, latency_s,
         ParamRange::closed(0.0, 10.0), "s", "delay of peer messages, rounded to control ticks");
  b.real("channel.drop_rate", &PeerChannelParams::drop_rate, drop_rate,
         ParamRange::closed(0.0, 1.0), "",
         "probability that a peer message is lost (1: the peers never hear each other)");
  return b;
}

namespace {

Eigen::Isometry3d yaw_pose(double x_m, double y_m, double z_m, double yaw_deg) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(x_m, y_m, z_m);
  return X;
}

const ChoiceTable<BodyShape> kBodyShapes{
    {"box", BodyShape::kBox}, {"sphere", BodyShape::kSphere}, {"mesh", BodyShape::kMesh}};

}  // namespace

RobotSpec RobotPlacement::spec(std::string name) const {
  RobotSpec robot;
  robot.name = std::move(name);
  robot.urdf = urdf;
  robot.X_WB = yaw_pose(x_m, y_m, z_m, yaw_deg);
  robot.fixed_base = true;
  robot.material.friction = friction;
  return robot;
}

ParamBinding<RobotPlacement> robot_binding(const std::string& prefix, const RobotPlacement& d) {
  using R = RobotPlacement;
  const ParamRange position = ParamRange::closed(-100.0, 100.0);
  ParamBinding<R> b;
  b.file(prefix + ".urdf", &R::urdf, d.urdf.string(),
         "robot URDF, in the data folder or absolute (a .chains.toml beside it names its chains)");
  b.real(prefix + ".base_x_m", &R::x_m, d.x_m, position, "m", "base position x in W");
  b.real(prefix + ".base_y_m", &R::y_m, d.y_m, position, "m", "base position y in W");
  b.real(prefix + ".base_z_m", &R::z_m, d.z_m, position, "m", "base position z in W");
  b.real(prefix + ".base_yaw_deg", &R::yaw_deg, d.yaw_deg, ParamRange::closed(-360.0, 360.0), "deg",
         "base turned about z of W");
  b.real(prefix + ".friction", &R::friction, d.friction, ParamRange::closed(0.0, 10.0), "",
         "friction coefficient of the robot's links");
  return b;
}

BodySpec BodyPlacement::spec(std::string name) const {
  BodySpec body;
  body.name = std::move(name);
  body.shape = shape;
  body.size_m = Eigen::Vector3d(size_x_m, size_y_m, size_z_m);
  body.radius_m = radius_m;
  body.mesh = mesh;
  body.mesh_scale = Eigen::Vector3d::Constant(mesh_scale);
  body.mass_kg = mass_kg;
  body.X_WB = yaw_pose(x_m, y_m, z_m, yaw_deg);
  body.material.friction = friction;
  return body;
}

ParamBinding<BodyPlacement> body_binding(const std::string& prefix, const BodyPlacement& d) {
  using B = BodyPlacement;
  const ParamRange position = ParamRange::closed(-100.0, 100.0);
  const ParamRange size{0.0, 100.0, true, false};
  ParamBinding<B> b;
  b.choice(prefix + ".shape", &B::shape, kBodyShapes, d.shape, "collision shape");
  b.file(prefix + ".mesh", &B::mesh, d.mesh.string(),
         "mesh file (OBJ or STL) of a mesh body, in the data folder or absolute");
  b.real(prefix + ".mesh_scale", &B::mesh_scale, d.mesh_scale, size, "", "scale of the mesh");
  b.real(prefix + ".size_x_m", &B::size_x_m, d.size_x_m, size, "m", "box edge along x");
  b.real(prefix + ".size_y_m", &B::size_y_m, d.size_y_m, size, "m", "box edge along y");
  b.real(prefix + ".size_z_m", &B::size_z_m, d.size_z_m, size, "m", "box edge along z");
  b.real(prefix + ".radius_m", &B::radius_m, d.radius_m, size, "m", "sphere radius");
  b.real(prefix + ".mass_kg", &B::mass_kg, d.mass_kg, ParamRange::closed(0.0, 1e4), "kg",
         "mass; 0 makes the body static");
  b.real(prefix + ".x_m", &B::x_m, d.x_m, position, "m", "position x in W");
  b.real(prefix + ".y_m", &B::y_m, d.y_m, position, "m", "position y in W");
  b.real(prefix + ".z_m", &B::z_m, d.z_m, position, "m", "position z in W");
  b.real(prefix + ".yaw_deg", &B::yaw_deg, d.yaw_deg, ParamRange::closed(-360.0, 360.0), "deg",
         "turned about z of W");
  b.real(prefix + ".friction", &B::friction, d.friction, ParamRange::closed(0.0, 10.0), "",
         "friction coefficient");
  return b;
}

}  // namespace tandem
