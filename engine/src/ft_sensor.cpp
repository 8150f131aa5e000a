// Wrist force/torque sensors of a World.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "world_impl.hpp"

namespace tandem {

using detail::apply_material;
using detail::require;
using detail::to_bt;
using detail::to_eigen;

SensorHandle World::add_ft_sensor(MultiBodyHandle robot, int link, const Eigen::Isometry3d& X_LS) {
  const MultiBody& mb = multibody(robot);
  require(link >= 0 && link < mb.num_links(),
          "ft sensor: link " + format_double(link) + " out of range for '" + mb.name() + "'");
  auto sensor = std::make_unique<Sensor>();
  sensor->robot = robot;
  sensor->link = link;
  sensor->X_LS = X_LS;
  sensor->on_tool.resize(static_cast<std::size_t>(mb.num_links()));
  for (int l = 0; l < mb.num_links(); ++l) {
    sensor->on_tool[static_cast<std::size_t>(l)] = mb.is_in_subtree(l, link) ? 1 : 0;
  }
  sensors_.push_back(std::move(sensor));
  return SensorHandle{static_cast<int>(sensors_.size()) - 1};
}

const Wrench& World::sensor_wrench(SensorHandle sensor) const {
  return sensors_.at(static_cast<std::size_t>(sensor.index))->wrench_S;
}

void World::update_sensors() {
  if (sensors_.empty()) return;
  const double inv_dt = 1.0 / params_.step_s;
  btDispatcher& dispatcher = *impl_->dispatcher;
  const int manifolds = dispatcher.getNumManifolds();
  for (auto& sensor_ptr : sensors_) {
    Sensor& s = *sensor_ptr;
    const MultiBody& mb = multibody(s.robot);
    const btMultiBody* target = mb.body_.get();
    const Eigen::Isometry3d X_WS = mb.link_pose(s.link) * s.X_LS;
    const Eigen::Vector3d p_WS = X_WS.translation();
    Eigen::Vector3d f_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d tau_W = Eigen::Vector3d::Zero();
    auto on_tool = [&](const btCollisionObject* object) {
      const btMultiBodyLinkCollider* collider = btMultiBodyLinkCollider::upcast(object);
      return collider != nullptr && collider->m_multiBody == target &&
             s.on_tool[static_cast<std::size_t>(collider->m_link + 1)] != 0;
    };
    for (int m = 0; m < manifolds; ++m) {
      const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
      const bool tool0 = on_tool(manifold->getBody0());
      const bool tool1 = on_tool(manifold->getBody1());
      if (tool0 == tool1) continue;  // not touching the tool, or internal to it
      const double sign = tool0 ? 1.0 : -1.0;
      for (int k = 0; k < manifold->getNumContacts(); ++k) {
        const btManifoldPoint& pt = manifold->getContactPoint(k);
        const btVector3 impulse = pt.m_normalWorldOnB * pt.m_appliedImpulse +
                                  pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                  pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
        const Eigen::Vector3d f = sign * inv_dt * to_eigen(impulse);
        const Eigen::Vector3d p =
            to_eigen(tool0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
        f_W += f;
        tau_W += (p - p_WS).cross(f);
      }
    }
    for (const auto& g_ptr : grasps_) {
      const Grasp& g = *g_ptr;
      if (!g.active || g.robot.index != s.robot.index ||
          s.on_tool[static_cast<std::size_t>(g.link)] == 0) {
        continue;
      }
      const Eigen::Isometry3d X_WC = mb.com_pose(g.link);
      const Eigen::Vector3d p_WPivot = X_WC * g.p_CPivot;
      const Eigen::Matrix3d R_WFrame = X_WC.linear() * g.R_CFrame;
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      Eigen::Vector3d tau = Eigen::Vector3d::Zero();
      for (int row = 0; row < 3; ++row) {
        f[row] = g.constraint->getAppliedImpulse(row) * inv_dt;
        tau += R_WFrame.col(row) * (g.constraint->getAppliedImpulse(row + 3) * inv_dt);
      }
      f_W += f;
      tau_W += tau + (p_WPivot - p_WS).cross(f);
    }
    const Eigen::Matrix3d R_SW = X_WS.linear().transpose();
    s.wrench_S.head<3>() = R_SW * f_W;
    s.wrench_S.tail<3>() = R_SW * tau_W;
  }
}

}  // namespace tandem
