#include "tandem/engine/ft_noise.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

void check(bool ok, const char* field, double value, const char* expected) {
  if (!ok) {
    std::ostringstream out;
    out << "ft_noise." << field << " must be " << expected << ", got " << value;
    throw InputError(out.str());
  }
}

// Uniform in (0, 1) from the top 53 bits; independent of the standard library's distributions,
// so sequences are the same with every compiler.
double uniform(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

// Two independent standard normals by Box-Muller from two uniforms.
void normal_pair(std::mt19937_64& rng, double& a, double& b) {
  const double radius = std::sqrt(-2.0 * std::log(uniform(rng)));
  const double angle = 2.0 * std::numbers::pi * uniform(rng);
  a = radius * std::cos(angle);
  b = radius * std::sin(angle);
}

Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  Eigen::Vector3d d;
  double unused = 0.0;
  normal_pair(rng, d[0], d[1]);
  normal_pair(rng, d[2], unused);
  const double n = d.norm();
  return n > 0.0 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitZ();
}

}  // namespace

void FtNoiseParams::validate() const {
  check(std::isfinite(force_noise_std_n) && force_noise_std_n >= 0.0, "force_noise_std_n",
        force_noise_std_n, ">= 0");
  check(std::isfinite(torque_noise_std_n_m) && torque_noise_std_n_m >= 0.0, "torque_noise_std_n_m",
        torque_noise_std_n_m, ">= 0");
  for (int k = 0; k < 3; ++k) {
    check(std::isfinite(force_bias_n[k]), "force_bias_n", force_bias_n[k], "finite");
    check(std::isfinite(torque_bias_n_m[k]), "torque_bias_n_m", torque_bias_n_m[k], "finite");
  }
  check(dropout_probability >= 0.0 && dropout_probability <= 1.0, "dropout_probability",
        dropout_probability, "in [0, 1]");
  check(spike_probability >= 0.0 && spike_probability <= 1.0, "spike_probability",
        spike_probability, "in [0, 1]");
  check(std::isfinite(spike_force_n) && spike_force_n >= 0.0, "spike_force_n", spike_force_n,
        ">= 0");
  check(std::isfinite(spike_torque_n_m) && spike_torque_n_m >= 0.0, "spike_torque_n_m",
        spike_torque_n_m, ">= 0");
}

FtNoiseModel::FtNoiseModel(const FtNoiseParams& params) : params_(params) { params_.validate(); }

FtReading FtNoiseModel::apply(const Eigen::Matrix<double, 6, 1>& true_wrench_S,
                              std::mt19937_64& rng) {
  // The fault draws and the noise are drawn every call in a fixed order; only a spike's
  // directions are drawn when it happens.
  const bool drop = uniform(rng) < params_.dropout_probability;
  const bool spike = uniform(rng) < params_.spike_probability;
  Eigen::Matrix<double, 6, 1> noise;
  for (int k = 0; k < 6; k += 2) normal_pair(rng, noise[k], noise[k + 1]);

  FtReading reading;
  if (drop) {
    reading.wrench_S = last_;
    reading.valid = false;
    return reading;
  }
  reading.wrench_S = true_wrench_S;
  reading.wrench_S.head<3>() += params_.force_bias_n + params_.force_noise_std_n * noise.head<3>();
  reading.wrench_S.tail<3>() +=
      params_.torque_bias_n_m + params_.torque_noise_std_n_m * noise.tail<3>();
  if (spike) {
    reading.wrench_S.head<3>() += params_.spike_force_n * random_direction(rng);
    reading.wrench_S.tail<3>() += params_.spike_torque_n_m * random_direction(rng);
    reading.spike = true;
  }
  last_ = reading.wrench_S;
  return reading;
}

}  // namespace tandem
