#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "tandem/engine/ft_noise.hpp"
#include "tandem/tasks/episode.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/peer_channel.hpp"
#include "tandem/tasks/scene.hpp"

namespace tandem {

/// The rates and solver of a world (`physics.dt_s`, `physics.solver_iterations`,
/// `control.rate_hz`).
struct WorldConfig {
  double physics_dt_s = 1e-3;
  int solver_iterations = 10;
  double control_rate_hz = 1000.0;
  /// `record.rate_hz` and `record.contacts` (Bullet worlds): what `--record` keeps; the runner
  /// reads them.
  double record_rate_hz = 50.0;
  bool record_contacts = false;

  /// EpisodeClock::from_rates(physics_dt_s, control_rate_hz).
  EpisodeClock clock() const { return EpisodeClock::from_rates(physics_dt_s, control_rate_hz); }
  /// clock() for `periods` periods of a motion at `frequency_hz`, one window per period (the
  /// period rounded to whole ticks). InputError naming control.rate_hz unless a period spans at
  /// least 3 ticks (`what` names the period in the message: "wiping period").
  EpisodeClock periodic_clock(double frequency_hz, int periods, std::string_view what) const;
};

/// `physics.dt_s`, `control.rate_hz` and, for Bullet worlds, `physics.solver_iterations`,
/// `record.rate_hz` and `record.contacts`.
ParamBinding<WorldConfig> world_binding(const WorldConfig& defaults, bool bullet);

/// One arm's Cartesian impedance, `<prefix>.stiffness_n_per_m` (x, y), `..._z_n_per_m`,
/// rotational stiffness and damping (P3 IV-A: 1000/1000/500 N/m, 100 N m/rad) and the
/// null-space posture stiffness `<prefix>.nullspace_nm_per_rad`.
struct ImpedanceConfig {
  double stiffness_xy_n_per_m = 1000.0;
  double stiffness_z_n_per_m = 500.0;
  double stiffness_nm_per_rad = 100.0;
  double damping_ns_per_m = 60.0;
  double damping_nms_per_rad = 6.0;
  /// Null-space posture stiffness of a redundant arm towards its start posture (0: none).
  double nullspace_nm_per_rad = 0.0;

  /// Writes the gains into a command.
  void apply(ArmCommand& command) const;
};

ParamBinding<ImpedanceConfig> impedance_binding(const std::string& prefix,
                                                const ImpedanceConfig& defaults = {});

/// A wrist F/T sensor's noise (`<prefix>.force_std_n`, `.torque_std_nm`, `.dropout`), engine's
/// FtNoiseParams.
ParamBinding<FtNoiseParams> ft_noise_binding(const std::string& prefix);

/// `channel.latency_s` and `channel.drop_rate` of the peer channels.
ParamBinding<PeerChannelParams> channel_binding(double latency_s = 0.0, double drop_rate = 0.0);

/// A robot of the scene as scenario parameters: `<prefix>.urdf` (a file of the data folder, or
/// absolute), its base pose `<prefix>.base_x_m`, `.base_y_m`, `.base_z_m`, `.base_yaw_deg` (a
/// turn about z of W) and its links' `<prefix>.friction`.
struct RobotPlacement {
  std::filesystem::path urdf;
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_deg = 0.0;
  double friction = 0.5;
  /// The scene entry called `name` (fixed base).
  RobotSpec spec(std::string name) const;
};
ParamBinding<RobotPlacement> robot_binding(const std::string& prefix,
                                           const RobotPlacement& defaults);

/// A rigid body of the scene as scenario parameters: `<prefix>.shape` (box, sphere or mesh),
/// `.mesh` (the mesh file when the shape is mesh) and `.mesh_scale`, `.size_x_m`, `.size_y_m`,
/// `.size_z_m` (box), `.radius_m` (sphere), `.mass_kg` (0: static), the pose `.x_m`, `.y_m`,
/// `.z_m`, `.yaw_deg` and `.friction`.
struct BodyPlacement {
  BodyShape shape = BodyShape::kBox;
  std::filesystem::path mesh;
  double mesh_scale = 1.0;
  double size_x_m = 0.1;
  double size_y_m = 0.1;
  double size_z_m = 0.1;
  double radius_m = 0.05;
  double mass_kg = 1.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_deg = 0.0;
  double friction = 0.5;
  /// The scene entry called `name`.
  BodySpec spec(std::string name) const;
};
ParamBinding<BodyPlacement> body_binding(const std::string& prefix, const BodyPlacement& defaults);

}  // namespace tandem
