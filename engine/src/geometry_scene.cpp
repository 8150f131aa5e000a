#include "tandem/engine/geometry_scene.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/triangle_mesh.hpp"

namespace tandem {

class MeshBvh {
 public:
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> model;
};

std::shared_ptr<const MeshBvh> make_mesh_bvh(const TriangleMesh& mesh) {
  if (mesh.triangles.empty())
    throw InputError(mesh.source + ": cannot build a BVH of an empty mesh");
  auto bvh = std::make_shared<MeshBvh>();
  bvh->model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> points(mesh.vertices_m.begin(), mesh.vertices_m.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    triangles.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                           static_cast<std::size_t>(t[2]));
  }
  bvh->model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
  bvh->model->addSubModel(points, triangles);
  bvh->model->endModel();
  bvh->model->computeLocalAABB();
  return bvh;
}

struct GeometryScene::Impl {
  struct Object {
    std::string name;
    std::unique_ptr<fcl::CollisionObjectd> fcl_object;
    std::shared_ptr<const MeshBvh> bvh;  // keeps a shared mesh alive
  };
  std::vector<Object> objects;

  int add(std::string name, std::shared_ptr<fcl::CollisionGeometryd> geometry,
          std::shared_ptr<const MeshBvh> bvh, const Eigen::Isometry3d& X_WO) {
    if (name.empty()) throw InputError("geometry scene: object name must not be empty");
    for (const Object& o : objects) {
      if (o.name == name) throw InputError("geometry scene: name '" + name + "' is already used");
    }
    Object o;
    o.name = std::move(name);
    o.fcl_object = std::make_unique<fcl::CollisionObjectd>(std::move(geometry), X_WO);
    o.fcl_object->computeAABB();
    o.bvh = std::move(bvh);
    objects.push_back(std::move(o));
    return static_cast<int>(objects.size()) - 1;
  }

  const Object& at(int i) const {
    assert(i >= 0 && i < static_cast<int>(objects.size()));
    return objects[static_cast<std::size_t>(i)];
  }
};

GeometryScene::GeometryScene() : impl_(std::make_unique<Impl>()) {}
GeometryScene::~GeometryScene() = default;

int GeometryScene::add_mesh(std::string name, std::shared_ptr<const MeshBvh> bvh,
                            const Eigen::Isometry3d& X_WO) {
  if (!bvh) throw InputError("geometry scene: mesh object '" + name + "' has no BVH");
  std::shared_ptr<fcl::CollisionGeometryd> geometry = bvh->model;
  return impl_->add(std::move(name), std::move(geometry), std::move(bvh), X_WO);
}

int GeometryScene::add_box(std::string name, const Eigen::Vector3d& size_m,
                           const Eigen::Isometry3d& X_WO) {
  if (!size_m.allFinite() || size_m.minCoeff() <= 0.0) {
    throw InputError("geometry scene: box '" + name + "' needs positive sizes");
  }
  return impl_->add(std::move(name), std::make_shared<fcl::Boxd>(size_m), nullptr, X_WO);
}

int GeometryScene::add_sphere(std::string name, double radius_m, const Eigen::Isometry3d& X_WO) {
  if (!std::isfinite(radius_m) || radius_m <= 0.0) {
    throw InputError("geometry scene: sphere '" + name + "' needs a positive radius");
  }
  return impl_->add(std::move(name), std::make_shared<fcl::Sphered>(radius_m), nullptr, X_WO);
}

int GeometryScene::size() const { return static_cast<int>(impl_->objects.size()); }

const std::string& GeometryScene::name(int object) const { return impl_->at(object).name; }

int GeometryScene::find(std::string_view object_name) const {
  for (std::size_t i = 0; i < impl_->objects.size(); ++i) {
    if (impl_->objects[i].name == object_name) return static_cast<int>(i);
  }
  return -1;
}

void GeometryScene::set_pose(int object, const Eigen::Isometry3d& X_WO) {
  fcl::CollisionObjectd& o = *impl_->objects.at(static_cast<std::size_t>(object)).fcl_object;
  o.setTransform(X_WO);
  o.computeAABB();
}

Eigen::Isometry3d GeometryScene::pose(int object) const {
  return impl_->at(object).fcl_object->getTransform();
}

DistanceResult GeometryScene::distance(int a, int b) const {
  fcl::DistanceRequestd request(true);
  fcl::DistanceResultd result;
  fcl::distance(impl_->at(a).fcl_object.get(), impl_->at(b).fcl_object.get(), request, result);
  DistanceResult out;
  out.distance_m = result.min_distance;
  out.p_W_a = result.nearest_points[0];
  out.p_W_b = result.nearest_points[1];
  return out;
}

bool GeometryScene::in_contact(int a, int b) const {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  return fcl::collide(impl_->at(a).fcl_object.get(), impl_->at(b).fcl_object.get(), request,
                      result) > 0;
}

std::vector<ProximityPair> GeometryScene::pairs_within(double threshold_m,
                                                       int* exact_queries) const {
  if (!std::isfinite(threshold_m) || threshold_m < 0.0) {
    throw InputError("geometry scene: threshold must be >= 0");
  }
  const int n = size();
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  auto box = [&](int i) -> const fcl::AABBd& { return impl_->at(i).fcl_object->getAABB(); };
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return box(x).min_[0] < box(y).min_[0] || (box(x).min_[0] == box(y).min_[0] && x < y);
  });
  std::vector<ProximityPair> pairs;
  int queries = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const fcl::AABBd& bi = box(order[i]);
    for (std::size_t j = i + 1; j < order.size(); ++j) {
      const fcl::AABBd& bj = box(order[j]);
      if (bj.min_[0] > bi.max_[0] + threshold_m) break;  // sorted by min x: no later overlap
      bool near = true;
      for (int k = 1; k < 3; ++k) {
        if (bj.min_[k] > bi.max_[k] + threshold_m || bi.min_[k] > bj.max_[k] + threshold_m) {
          near = false;
        }
      }
      if (!near) continue;
      ++queries;
      const int a = std::min(order[i], order[j]);
      const int b = std::max(order[i], order[j]);
      const double d = distance(a, b).distance_m;
      if (d < threshold_m) pairs.push_back({a, b, d});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const ProximityPair& x, const ProximityPair& y) {
    return x.a < y.a || (x.a == y.a && x.b < y.b);
  });
  if (exact_queries != nullptr) *exact_queries = queries;
  return pairs;
}

}  // namespace tandem
