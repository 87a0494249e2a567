#include "sim/sensors/lidar_raycaster.h"

#include <embree3/rtcore.h>

#include <cstring>
#include <limits>

namespace omnilivo {
namespace {

std::string deviceErrorText(RTCDevice device) {
  switch (rtcGetDeviceError(device)) {
    case RTC_ERROR_NONE:
      return "";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
    default:
      return "unknown error";
  }
}

}  // namespace

Result<std::unique_ptr<RayCaster>> RayCaster::create(SceneMesh mesh,
                                                     const std::string& embree_config) {
  if (mesh.triangles.size() != mesh.triangle_material.size()) {
    return Error{"ray caster: triangle_material size does not match triangles"};
  }
  const int nv = static_cast<int>(mesh.vertices_w.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    if (t.minCoeff() < 0 || t.maxCoeff() >= nv) {
      return Error{"ray caster: triangle " + std::to_string(i) +
                   " has a vertex index out of range"};
    }
    const int mat = mesh.triangle_material[i];
    if (mat < 0 || mat >= static_cast<int>(mesh.materials.size())) {
      return Error{"ray caster: triangle " + std::to_string(i) + " has material out of range"};
    }
  }
  for (const auto& v : mesh.vertices_w) {
    if (!v.allFinite()) return Error{"ray caster: non-finite vertex in scene mesh"};
  }

  std::unique_ptr<RayCaster> caster(new RayCaster());
  caster->mesh_ = std::move(mesh);
  RTCDevice device = rtcNewDevice(embree_config.c_str());
  if (device == nullptr) {
    return Error{"ray caster: rtcNewDevice(\"" + embree_config + "\") failed"};
  }
  caster->device_ = device;
  RTCScene scene = rtcNewScene(device);
  caster->scene_ = scene;
  const SceneMesh& m = caster->mesh_;
  if (!m.triangles.empty()) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           m.vertices_w.size()));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), m.triangles.size()));
    if (vb == nullptr || ib == nullptr) {
      rtcReleaseGeometry(geom);
      return Error{"ray caster: Embree buffer allocation failed: " + deviceErrorText(device)};
    }
    for (size_t i = 0; i < m.vertices_w.size(); ++i) {
      std::memcpy(vb + 3 * i, m.vertices_w[i].data(), 3 * sizeof(float));
    }
    for (size_t i = 0; i < m.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene);
  const std::string err = deviceErrorText(device);
  if (!err.empty()) return Error{"ray caster: Embree scene build failed: " + err};
  return caster;
}

RayCaster::~RayCaster() {
  if (scene_ != nullptr) rtcReleaseScene(scene_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
}

RayHit RayCaster::makeHit(float tfar, unsigned prim, float ngx, float ngy, float ngz) const {
  RayHit h;
  h.hit = true;
  h.distance = tfar;
  h.triangle = static_cast<int>(prim);
  h.material = mesh_.triangle_material[prim];
  const Eigen::Vector3f n(ngx, ngy, ngz);
  const float len = n.norm();
  h.normal_w = len > 0.f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
  return h;
}

RayHit RayCaster::intersect(const WorldRay& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = ray.origin_w.x();
  rh.ray.org_y = ray.origin_w.y();
  rh.ray.org_z = ray.origin_w.z();
  rh.ray.dir_x = ray.dir_w.x();
  rh.ray.dir_y = ray.dir_w.y();
  rh.ray.dir_z = ray.dir_w.z();
  rh.ray.tnear = ray.t_min;
  rh.ray.tfar = ray.t_max;
  rh.ray.time = 0.f;
  rh.ray.mask = std::numeric_limits<unsigned>::max();
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return RayHit{};
  return makeHit(rh.ray.tfar, rh.hit.primID, rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
}

void RayCaster::intersectPacket16(const WorldRay* rays, int n, RayHit* hits) const {
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    valid[i] = i < n ? -1 : 0;
    const WorldRay& r = rays[i < n ? i : 0];
    rh.ray.org_x[i] = r.origin_w.x();
    rh.ray.org_y[i] = r.origin_w.y();
    rh.ray.org_z[i] = r.origin_w.z();
    rh.ray.dir_x[i] = r.dir_w.x();
    rh.ray.dir_y[i] = r.dir_w.y();
    rh.ray.dir_z[i] = r.dir_w.z();
    rh.ray.tnear[i] = r.t_min;
    rh.ray.tfar[i] = r.t_max;
    rh.ray.time[i] = 0.f;
    rh.ray.mask[i] = std::numeric_limits<unsigned>::max();
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, scene_, &context, &rh);
  for (int i = 0; i < n; ++i) {
    hits[i] = rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID
                  ? RayHit{}
                  : makeHit(rh.ray.tfar[i], rh.hit.primID[i], rh.hit.Ng_x[i], rh.hit.Ng_y[i],
                            rh.hit.Ng_z[i]);
  }
}

void RayCaster::intersect(const std::vector<WorldRay>& rays, std::vector<RayHit>* hits,
                          RayQuery query) const {
  hits->resize(rays.size());
  const int n = static_cast<int>(rays.size());
  if (query == RayQuery::kSingle) {
    for (int i = 0; i < n; ++i) (*hits)[i] = intersect(rays[i]);
    return;
  }
  for (int i = 0; i < n; i += 16) {
    intersectPacket16(rays.data() + i, std::min(16, n - i), hits->data() + i);
  }
}

}  // namespace omnilivo
