#include "tandem/tasks/schema_pieces.hpp"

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
  return b;
}

void ImpedanceConfig::apply(ArmCommand& command) const {
  command.stiffness_n_per_m = {stiffness_xy_n_per_m, stiffness_xy_n_per_m, stiffness_z_n_per_m};
  command.stiffness_nm_per_rad.setConstant(stiffness_nm_per_rad);
  command.damping_ns_per_m.setConstant(damping_ns_per_m);
  command.damping_nms_per_rad.setConstant(damping_nms_per_rad);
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

}  // namespace tandem
