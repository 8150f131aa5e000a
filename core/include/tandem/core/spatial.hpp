#pragma once

#include <Eigen/Core>

namespace tandem {

/// The one 6-vector of tandem: a twist [v; w] (m/s; rad/s) or a wrench [f; tau] (N; N m), linear
/// part first. Frames are in the names of the variables (`V_WT`, `F_S_S`).
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

}  // namespace tandem
