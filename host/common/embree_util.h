#pragma once
// The few Embree calls hullgraph makes in more than one place: a device, triangle geometry
// whose vertices change per pose, and single rays.
#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <string>

#include "host/io/mesh_io.h"

namespace hg {

// Throws DeviceError with Embree's error code when no device can be made.
RTCDevice newEmbreeDevice();

// A triangle geometry holding `mesh` (committed, not attached).
RTCGeometry newTriangleGeometry(RTCDevice device, const TriangleMesh& mesh);
// Replaces the vertices of a geometry made by newTriangleGeometry with those of a mesh of the
// same topology (DeviceError otherwise) and recommits it; the scene still needs its commit.
void updateTriangleVertices(RTCGeometry geometry, const TriangleMesh& mesh);

RTCRayHit makeRayHit(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tnear, float tfar);
// True when something in `scene` lies on the ray between tnear and tfar.
bool rayOccluded(RTCScene scene, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tnear, float tfar);

}  // namespace hg
