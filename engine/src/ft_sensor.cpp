// Wrist force/torque sensors of a World.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "multibody_detail.hpp"
#include "world_impl.hpp"

namespace tandem {

using detail::require;
using detail::to_bt;
using detail::to_eigen;

Vector6d gravity_wrench_S(double mass_kg, const Eigen::Vector3d& p_SCom_S,
                          const Eigen::Matrix3d& R_WS, const Eigen::Vector3d& g_W) {
  Vector6d F_S;
  F_S.head<3>() = R_WS.transpose() * (mass_kg * g_W);
  F_S.tail<3>() = p_SCom_S.cross(Eigen::Vector3d(F_S.head<3>()));
  return F_S;
}

namespace {

// Velocities of the tool links in their COM frames, parents first: the sensor's link by a walk
// from the base, every other tool link from its parent (also a tool link).
void tool_velocities_local(const btMultiBody& body, const UrdfModel& model,
                           const std::vector<int>& tool_links, const std::vector<int>& slot,
                           std::vector<Eigen::Vector3d>& w_C, std::vector<Eigen::Vector3d>& v_C) {
  btVector3 w;
  btVector3 v;
  detail::link_com_velocity_local(body, MultiBody::bullet_link(tool_links[0]), w, v);
  w_C[0] = to_eigen(w);
  v_C[0] = to_eigen(v);
  for (std::size_t k = 1; k < tool_links.size(); ++k) {
    const int link = tool_links[k];
    const int joint = model.links[static_cast<std::size_t>(link)].parent_joint;
    const int parent = model.joints[static_cast<std::size_t>(joint)].parent_link;
    const std::size_t p = static_cast<std::size_t>(slot[static_cast<std::size_t>(parent)]);
    detail::child_com_velocity_local(body, MultiBody::bullet_link(link), to_bt(w_C[p]),
                                     to_bt(v_C[p]), w, v);
    w_C[k] = to_eigen(w);
    v_C[k] = to_eigen(v);
  }
}

}  // namespace

SensorHandle World::add_ft_sensor(MultiBodyHandle robot, int link, const Eigen::Isometry3d& X_LS) {
  const MultiBody& mb = multibody(robot);
  require(link >= 0 && link < mb.num_links(),
          "ft sensor: link " + format_double(link) + " out of range for '" + mb.name() + "'");
  auto sensor = std::make_unique<Sensor>();
  Sensor& s = *sensor;
  s.robot = robot;
  s.link = link;
  s.X_LS = X_LS;
  const std::size_t n = static_cast<std::size_t>(mb.num_links());
  s.on_tool.assign(n, 0);
  s.slot.assign(n, -1);
  const btMultiBody& body = mb.bullet();
  // Links are ordered parents first, so the subtree comes out parents first too.
  for (int l = link; l < mb.num_links(); ++l) {
    if (!mb.is_in_subtree(l, link)) continue;
    const int b = MultiBody::bullet_link(l);
    s.on_tool[static_cast<std::size_t>(l)] = 1;
    s.slot[static_cast<std::size_t>(l)] = static_cast<int>(s.tool_links.size());
    s.tool_links.push_back(l);
    s.mass_kg.push_back(b < 0 ? body.getBaseMass() : body.getLinkMass(b));
    s.inertia_C.push_back(to_eigen(b < 0 ? body.getBaseInertia() : body.getLinkInertia(b)));
  }
  const std::size_t k = s.tool_links.size();
  s.w_C.resize(k);
  s.v_C.resize(k);
  s.w_W_previous.resize(k);
  s.v_W_previous.resize(k);
  tool_velocities_local(body, mb.model(), s.tool_links, s.slot, s.w_C, s.v_C);
  for (std::size_t i = 0; i < k; ++i) {
    const Eigen::Matrix3d R_WC = mb.com_pose(s.tool_links[i]).linear();
    s.w_W_previous[i] = R_WC * s.w_C[i];
    s.v_W_previous[i] = R_WC * s.v_C[i];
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
  const Eigen::Vector3d& g_W = params_.gravity_W;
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
    // Contacts of the tool with anything else: impulse / dt at each contact point.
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
    // Grasp welds on tool links: the constraint impulses / dt (they carry the grasped bodies).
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
    // External forces on tool links (add_link_force): at the centre of mass, with their torque.
    if (mb.has_link_forces_) {
      for (const int link : s.tool_links) {
        const Eigen::Vector3d f = mb.link_force_W_.col(link);
        f_W += f;
        tau_W += (mb.com_pose(link).translation() - p_WS).cross(f) + mb.link_torque_W_.col(link);
      }
    }
    // Weight minus rate of change of momentum of each tool link, from this step's and the last
    // step's velocities (Bullet integrates v += a dt before x += v dt, so the difference is the
    // step's acceleration): m (g - a) at the COM, and -(I w' + w x I w) about it.
    tool_velocities_local(*target, mb.model(), s.tool_links, s.slot, s.w_C, s.v_C);
    for (std::size_t i = 0; i < s.tool_links.size(); ++i) {
      const Eigen::Isometry3d X_WC = mb.com_pose(s.tool_links[i]);
      const Eigen::Matrix3d& R_WC = X_WC.linear();
      const Eigen::Vector3d w_W = R_WC * s.w_C[i];
      const Eigen::Vector3d v_W = R_WC * s.v_C[i];
      const Eigen::Vector3d a_W = (v_W - s.v_W_previous[i]) * inv_dt;
      const Eigen::Vector3d alpha_W = (w_W - s.w_W_previous[i]) * inv_dt;
      s.v_W_previous[i] = v_W;
      s.w_W_previous[i] = w_W;
      const Eigen::Matrix3d I_W = R_WC * s.inertia_C[i].asDiagonal() * R_WC.transpose();
      const Eigen::Vector3d f = s.mass_kg[i] * (g_W - a_W);
      f_W += f;
      tau_W += (X_WC.translation() - p_WS).cross(f) - (I_W * alpha_W + w_W.cross(I_W * w_W));
    }
    const Eigen::Matrix3d R_SW = X_WS.linear().transpose();
    s.wrench_S.head<3>() = R_SW * f_W;
    s.wrench_S.tail<3>() = R_SW * tau_W;
  }
}

}  // namespace tandem
