#include "host/distance/fcl_peer.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

#include <cmath>

namespace hg {

namespace {

using Model = fcl::BVHModel<fcl::OBBRSSd>;

std::shared_ptr<Model> meshModel(const std::vector<Eigen::Vector3d>& vertices, const std::vector<fcl::Triangle>& tris) {
  auto m = std::make_shared<Model>();
  m->beginModel(int(tris.size()), int(vertices.size()));
  m->addSubModel(vertices, tris);
  m->endModel();
  return m;
}

}  // namespace

struct FclPeer::Impl {
  const RobotModel* robot;
  std::vector<size_t> linkIndex;  // frames index of each link model
  std::vector<std::shared_ptr<Model>> links;
  std::shared_ptr<fcl::OcTreed> octree;
  std::shared_ptr<Model> breps;
};

FclPeer::FclPeer(const RobotModel& robot, const OctreeObstacles* octree, const BrepHierarchy* breps, double resolution)
    : impl_(std::make_unique<Impl>()) {
  impl_->robot = &robot;
  for (size_t l = 1; l < robot.links.size() && l <= robot.dof(); ++l) {
    const TriangleMesh& m = robot.links[l];
    if (m.triangles.empty()) continue;
    std::vector<Eigen::Vector3d> v;
    for (const auto& p : m.vertices) v.push_back(p.cast<double>());
    std::vector<fcl::Triangle> t;
    for (const auto& tri : m.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
    impl_->links.push_back(meshModel(v, t));
    impl_->linkIndex.push_back(l);
  }
  if (octree && octree->leafCount()) {
    auto tree = std::make_shared<octomap::OcTree>(resolution);
    for (size_t i = 0; i < octree->leafCount(); ++i) {
      const Box3& b = octree->leaf(uint32_t(i));
      // The voxels [k r, (k + 1) r) that share volume with the leaf.
      const Eigen::Vector3d lo = (b.lo / resolution).array().floor(), hi = (b.hi / resolution).array().ceil();
      for (double x = lo.x(); x < hi.x(); ++x)
        for (double y = lo.y(); y < hi.y(); ++y)
          for (double z = lo.z(); z < hi.z(); ++z)
            tree->updateNode(octomap::point3d(float((x + 0.5) * resolution), float((y + 0.5) * resolution),
                                              float((z + 0.5) * resolution)),
                             true, /*lazy_eval=*/true);
    }
    tree->updateInnerOccupancy();
    tree->prune();  // eight occupied children become one: FCL's traversal sees the coarse leaves
    voxels_ = tree->getNumLeafNodes();
    impl_->octree = std::make_shared<fcl::OcTreed>(tree);
  }
  if (breps && breps->faceCount()) {
    std::vector<Eigen::Vector3d> v;
    std::vector<fcl::Triangle> t;
    for (size_t f = 0; f < breps->faceCount(); ++f)
      for (const Triangle3& tri : breps->face(uint32_t(f)).fan) {
        const int base = int(v.size());
        for (const Vec3& p : tri.v) v.push_back(p);
        t.emplace_back(base, base + 1, base + 2);
      }
    impl_->breps = meshModel(v, t);
  }
}

FclPeer::~FclPeer() = default;

template <class Fn>
void FclPeer::forEachPair(const std::vector<double>& q, Fn&& fn) const {
  const Impl& impl = *impl_;
  const auto frames = impl.robot->frames(q);
  for (size_t i = 0; i < impl.links.size(); ++i) {
    const fcl::Transform3d pose(frames[impl.linkIndex[i]].matrix());
    const fcl::CollisionObjectd link(impl.links[i], pose);
    for (const auto& geometry : {std::shared_ptr<fcl::CollisionGeometryd>(impl.octree),
                                 std::shared_ptr<fcl::CollisionGeometryd>(impl.breps)}) {
      if (!geometry) continue;
      const fcl::CollisionObjectd other(geometry, fcl::Transform3d::Identity());
      if (!fn(link, other)) return;
    }
  }
}

FclPeer::Result FclPeer::distance(const std::vector<double>& q) const {
  Result best;
  const fcl::DistanceRequestd request(/*enable_nearest_points=*/true);
  forEachPair(q, [&](const fcl::CollisionObjectd& link, const fcl::CollisionObjectd& other) {
    fcl::DistanceResultd result;
    fcl::distance(&link, &other, request, result);
    if (result.min_distance < best.distance) {
      best.distance = result.min_distance;
      best.a = result.nearest_points[0];
      best.b = result.nearest_points[1];
    }
    return true;
  });
  return best;
}

bool FclPeer::collides(const std::vector<double>& q) const {
  bool hit = false;
  const fcl::CollisionRequestd request;
  forEachPair(q, [&](const fcl::CollisionObjectd& link, const fcl::CollisionObjectd& other) {
    fcl::CollisionResultd result;
    hit = fcl::collide(&link, &other, request, result) > 0;
    return !hit;
  });
  return hit;
}

}  // namespace hg
