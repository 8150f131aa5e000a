// Cloth patches (btSoftBody) of a World.
#include <BulletSoftBody/btSoftBodyHelpers.h>

#include <cassert>
#include <cmath>

#include "world_impl.hpp"

namespace tandem {

using detail::apply_material;
using detail::require;
using detail::to_bt;
using detail::to_eigen;

void SoftPatchParams::validate() const {
  require(corner00_W.allFinite() && corner10_W.allFinite() && corner01_W.allFinite(),
          "soft_patch corners must be finite");
  require((corner10_W - corner00_W).cross(corner01_W - corner00_W).norm() > 1e-9,
          "soft_patch corners must span a non-degenerate rectangle");
  require(nodes_x >= 2 && nodes_y >= 2 && nodes_x * nodes_y <= 100000,
          "soft_patch.nodes_x and nodes_y must be >= 2, got " + format_double(nodes_x) + " x " +
              format_double(nodes_y));
  require(std::isfinite(mass_kg) && mass_kg > 0.0,
          "soft_patch.mass_kg must be > 0, got " + format_double(mass_kg));
  require(linear_stiffness > 0.0 && linear_stiffness <= 1.0,
          "soft_patch.linear_stiffness must be in (0, 1], got " + format_double(linear_stiffness));
  require(
      bending_stiffness > 0.0 && bending_stiffness <= 1.0,
      "soft_patch.bending_stiffness must be in (0, 1], got " + format_double(bending_stiffness));
  require(friction >= 0.0, "soft_patch.friction must be >= 0, got " + format_double(friction));
  require(damping >= 0.0 && damping < 1.0,
          "soft_patch.damping must be in [0, 1), got " + format_double(damping));
  require(position_iterations >= 1,
          "soft_patch.position_iterations must be >= 1, got " + format_double(position_iterations));
}

SoftBodyHandle World::add_soft_patch(std::string name, const SoftPatchParams& p) {
  p.validate();
  btSoftMultiBodyDynamicsWorld& w = *impl_->world;
  const Eigen::Vector3d c11 = p.corner10_W + p.corner01_W - p.corner00_W;
  std::unique_ptr<btSoftBody> owned(btSoftBodyHelpers::CreatePatch(
      w.getWorldInfo(), to_bt(p.corner00_W), to_bt(p.corner10_W), to_bt(p.corner01_W), to_bt(c11),
      p.nodes_x, p.nodes_y, 0, true));
  btSoftBody* sb = owned.get();
  btSoftBody::Material* material = sb->m_materials[0];
  material->m_kLST = p.linear_stiffness;
  btSoftBody::Material* bending = sb->appendMaterial();
  bending->m_kLST = p.bending_stiffness;
  sb->generateBendingConstraints(2, bending);
  sb->m_cfg.piterations = p.position_iterations;
  sb->m_cfg.kDF = p.friction;
  sb->m_cfg.kDP = p.damping;
  sb->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
  sb->setTotalMass(p.mass_kg, false);
  sb->getCollisionShape()->setMargin(0.005);
  w.addSoftBody(sb);
  auto soft = std::make_unique<Soft>();
  soft->name = std::move(name);
  soft->body = std::move(owned);
  softs_.push_back(std::move(soft));
  return SoftBodyHandle{static_cast<int>(softs_.size()) - 1};
}

void World::anchor_soft_node(SoftBodyHandle patch, const Eigen::Vector3d& p_W, BodyHandle body) {
  btSoftBody& sb = *softs_.at(static_cast<std::size_t>(patch.index))->body;
  Body& target = *bodies_.at(static_cast<std::size_t>(body.index));
  require(target.rigid->getInvMass() > 0.0,
          "soft anchor: body '" + target.name + "' must be dynamic");
  int best = 0;
  double best_d2 = INFINITY;
  for (int i = 0; i < sb.m_nodes.size(); ++i) {
    const double d2 = (to_eigen(sb.m_nodes[i].m_x) - p_W).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  sb.appendAnchor(best, target.rigid.get(), true, 1.0);
}

int World::soft_node_count(SoftBodyHandle patch) const {
  return softs_.at(static_cast<std::size_t>(patch.index))->body->m_nodes.size();
}

Eigen::Vector3d World::soft_node_position(SoftBodyHandle patch, int node) const {
  const btSoftBody& sb = *softs_.at(static_cast<std::size_t>(patch.index))->body;
  assert(node >= 0 && node < sb.m_nodes.size());
  return to_eigen(sb.m_nodes[node].m_x);
}

const std::string& World::soft_body_name(SoftBodyHandle patch) const {
  return softs_.at(static_cast<std::size_t>(patch.index))->name;
}

std::vector<std::array<int, 3>> World::soft_faces(SoftBodyHandle patch) const {
  const btSoftBody& sb = *softs_.at(static_cast<std::size_t>(patch.index))->body;
  const btSoftBody::Node* first = &sb.m_nodes[0];
  std::vector<std::array<int, 3>> faces;
  faces.reserve(static_cast<std::size_t>(sb.m_faces.size()));
  for (int f = 0; f < sb.m_faces.size(); ++f) {
    const btSoftBody::Face& face = sb.m_faces[f];
    faces.push_back({static_cast<int>(face.m_n[0] - first), static_cast<int>(face.m_n[1] - first),
                     static_cast<int>(face.m_n[2] - first)});
  }
  return faces;
}

}  // namespace tandem
