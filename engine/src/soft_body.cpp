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

namespace {

// Voxels per cell edge of btSoftBodyWorldInfo's field, btSparseSdf<3>.
constexpr int kSdfCellVoxels = 3;
// A collider needing more cells than this is left out of prepare_soft_contacts (the ground).
constexpr long kMaxPreparedCells = 4096;

// Makes the cells of `sdf` that cover the box [lo, hi] in the frame of `shape`.
void prepare_cells(btSparseSdf<3>& sdf, const btCollisionShape* shape, const btVector3& lo,
                   const btVector3& hi) {
  const btScalar cell_m = sdf.voxelsz * kSdfCellVoxels;
  long first[3];
  long count[3];
  for (int a = 0; a < 3; ++a) {
    first[a] = static_cast<long>(std::floor(lo[a] / cell_m));
    count[a] = static_cast<long>(std::floor(hi[a] / cell_m)) - first[a] + 1;
  }
  if (count[0] * count[1] * count[2] > kMaxPreparedCells) return;
  btVector3 normal;
  for (long i = 0; i < count[0]; ++i) {
    for (long j = 0; j < count[1]; ++j) {
      for (long k = 0; k < count[2]; ++k) {
        // The centre of the cell: Evaluate() builds the cell it falls in.
        const btVector3 p((first[0] + i + 0.5) * cell_m, (first[1] + j + 0.5) * cell_m,
                          (first[2] + k + 0.5) * cell_m);
        sdf.Evaluate(p, shape, normal, 0.0);
      }
    }
  }
}

// The region of `shape`'s frame in which a soft node may be queried against it: its bounding box
// in W (as it stands, for a static collider) or its bounding sphere (a moving one), widened by
// margin_m, in the shape's frame.
void prepare_shape(btSparseSdf<3>& sdf, const btCollisionShape* shape, const btTransform& X_WS,
                   bool is_static, double margin_m) {
  btTransform identity;
  identity.setIdentity();
  btVector3 lo;
  btVector3 hi;
  if (is_static) {
    btVector3 lo_W;
    btVector3 hi_W;
    shape->getAabb(X_WS, lo_W, hi_W);
    const btVector3 widen(margin_m, margin_m, margin_m);
    lo_W -= widen;
    hi_W += widen;
    const btTransform X_SW = X_WS.inverse();
    lo.setValue(INFINITY, INFINITY, INFINITY);
    hi.setValue(-INFINITY, -INFINITY, -INFINITY);
    for (int corner = 0; corner < 8; ++corner) {
      const btVector3 c_W((corner & 1) ? hi_W.x() : lo_W.x(), (corner & 2) ? hi_W.y() : lo_W.y(),
                          (corner & 4) ? hi_W.z() : lo_W.z());
      const btVector3 c_S = X_SW * c_W;
      lo.setMin(c_S);
      hi.setMax(c_S);
    }
  } else {
    shape->getAabb(identity, lo, hi);
    const btVector3 centre = 0.5 * (lo + hi);
    const btScalar radius = 0.5 * (hi - lo).length() + margin_m;
    const btVector3 r(radius, radius, radius);
    lo = centre - r;
    hi = centre + r;
  }
  prepare_cells(sdf, shape, lo, hi);
}

}  // namespace

void World::prepare_soft_contacts(SoftBodyHandle patch, double margin_m) {
  require(std::isfinite(margin_m) && margin_m >= 0.0,
          "prepare_soft_contacts: margin_m must be >= 0, got " + format_double(margin_m));
  const btSoftBody& sb = *softs_.at(static_cast<std::size_t>(patch.index))->body;
  btSoftMultiBodyDynamicsWorld& w = *impl_->world;
  btSparseSdf<3>& sdf = w.getWorldInfo().m_sparsesdf;
  const btCollisionObjectArray& objects = w.getCollisionObjectArray();
  for (int i = 0; i < objects.size(); ++i) {
    const btCollisionObject* object = objects[i];
    if (btSoftBody::upcast(object) != nullptr) continue;
    if (sb.m_collisionDisabledObjects.findLinearSearch(object) !=
        sb.m_collisionDisabledObjects.size()) {
      continue;
    }
    const bool is_static = object->isStaticObject();
    const btCollisionShape* shape = object->getCollisionShape();
    if (shape->isCompound()) {
      const auto* compound = static_cast<const btCompoundShape*>(shape);
      for (int c = 0; c < compound->getNumChildShapes(); ++c) {
        prepare_shape(sdf, compound->getChildShape(c),
                      object->getWorldTransform() * compound->getChildTransform(c), is_static,
                      margin_m);
      }
    } else {
      prepare_shape(sdf, shape, object->getWorldTransform(), is_static, margin_m);
    }
  }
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
