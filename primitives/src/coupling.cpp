#include "tandem/primitives/coupling.hpp"

#include <algorithm>
#include <cassert>
#include <string>

#include "learning_checks.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace lc = learning_checks;

void VirtualSpringParams::validate() const {
  lc::require_positive("spring.stiffness_n_per_m", stiffness_n_per_m);
  lc::require_finite("spring.rest_distance_m", rest_distance_m);
}

double object_spring_force_n(const VirtualSpringParams& params, double object_m, double robot_m) {
  return params.stiffness_n_per_m * (object_m - robot_m);
}

double peer_spring_force_n(const VirtualSpringParams& params, double robot_m, double peer_m) {
  return params.stiffness_n_per_m * (params.rest_distance_m - (robot_m - peer_m));
}

ForceCoupling::ForceCoupling(const Eigen::VectorXd& velocity_gains_m_per_n,
                             const Eigen::VectorXd& acceleration_gains_per_n)
    : velocity_gains_(velocity_gains_m_per_n), acceleration_gains_(acceleration_gains_per_n) {
  lc::require_at_least("coupling.dofs", static_cast<int>(velocity_gains_.size()), 1);
  if (acceleration_gains_.size() != velocity_gains_.size()) {
    lc::fail("coupling.acceleration_gains_per_n size",
             "the number of velocity gains (" + std::to_string(velocity_gains_.size()) + ")",
             acceleration_gains_.size());
  }
  for (Eigen::Index i = 0; i < velocity_gains_.size(); ++i) {
    lc::require_finite(lc::indexed("coupling.velocity_gain_m_per_n", i), velocity_gains_[i]);
    lc::require_finite(lc::indexed("coupling.acceleration_gain_per_n", i), acceleration_gains_[i]);
  }
}

ForceCoupling::ForceCoupling(int dofs, double velocity_gain_m_per_n, double acceleration_gain_per_n)
    : ForceCoupling(Eigen::VectorXd::Constant(std::max(dofs, 0), velocity_gain_m_per_n),
                    Eigen::VectorXd::Constant(std::max(dofs, 0), acceleration_gain_per_n)) {}

void ForceCoupling::feedback(const Eigen::Ref<const Eigen::VectorXd>& desired_force_n,
                             const Eigen::Ref<const Eigen::VectorXd>& actual_force_n,
                             Eigen::Ref<Eigen::VectorXd> c_fb) const {
  assert(desired_force_n.size() == dofs() && actual_force_n.size() == dofs());
  assert(c_fb.size() == dofs());
  c_fb = velocity_gains_.cwiseProduct(desired_force_n - actual_force_n);
}

void ForceCoupling::velocity_coupling(const Eigen::Ref<const Eigen::VectorXd>& desired_force_n,
                                      const Eigen::Ref<const Eigen::VectorXd>& actual_force_n,
                                      const Eigen::Ref<const Eigen::VectorXd>& feedforward,
                                      Eigen::Ref<Eigen::VectorXd> coupling) const {
  assert(feedforward.size() == dofs() && coupling.size() == dofs());
  assert(desired_force_n.size() == dofs() && actual_force_n.size() == dofs());
  coupling = velocity_gains_.cwiseProduct(desired_force_n - actual_force_n) + feedforward;
}

void ForceCoupling::acceleration_coupling(const Eigen::Ref<const Eigen::VectorXd>& desired_force_n,
                                          const Eigen::Ref<const Eigen::VectorXd>& actual_force_n,
                                          Eigen::Ref<Eigen::VectorXd> coupling) const {
  assert(desired_force_n.size() == dofs() && actual_force_n.size() == dofs());
  assert(coupling.size() == dofs());
  coupling = acceleration_gains_.cwiseProduct(desired_force_n - actual_force_n);
}

}  // namespace tandem
