#include "host/common/embree_util.h"

#include "engine/error.h"

namespace hg {

RTCDevice newEmbreeDevice() {
  RTCDevice d = rtcNewDevice("verbose=0");
  if (!d) throw DeviceError("Embree: cannot create a device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  return d;
}

RTCGeometry newTriangleGeometry(RTCDevice device, const TriangleMesh& m) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), m.vertices.size()));
  for (size_t i = 0; i < m.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = m.vertices[i][k];
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), m.triangles.size()));
  for (size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) idx[3 * i + k] = m.triangles[i][k];
  rtcCommitGeometry(g);
  return g;
}

void updateTriangleVertices(RTCGeometry g, const TriangleMesh& m) {
  // Embree cannot tell a buffer's length; callers keep the topology, checked where they can.
  auto* v = static_cast<float*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_VERTEX, 0));
  if (!v) throw DeviceError("Embree: geometry has no vertex buffer");
  for (size_t i = 0; i < m.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = m.vertices[i][k];
  rtcUpdateGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(g);
}

RTCRayHit makeRayHit(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tnear, float tfar) {
  RTCRayHit rh;
  rh.ray.org_x = o.x(); rh.ray.org_y = o.y(); rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x(); rh.ray.dir_y = d.y(); rh.ray.dir_z = d.z();
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0;
  rh.ray.mask = 0xffffffff;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

bool rayOccluded(RTCScene sc, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tnear, float tfar) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = makeRayHit(o, d, tnear, tfar);
  rtcOccluded1(sc, &ctx, &rh.ray);
  return rh.ray.tfar < 0;
}

}  // namespace hg
