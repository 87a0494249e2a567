#pragma once
// RayCaster: an Embree 3 BVH over a SceneMesh (RAII over the device and scene). intersect() is
// const and thread-safe once built. Rays are world-frame origin + unit direction; a hit reports
// the distance along the ray, the triangle's material and its geometric normal.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/status.h"
#include "sim/world/scene_mesh.h"

struct RTCDeviceTy;
struct RTCSceneTy;

namespace omnilivo {

struct WorldRay {
  Eigen::Vector3f origin_w;
  Eigen::Vector3f dir_w;  // unit length: then `distance` is in metres
  float t_min = 0.f;
  float t_max = 1e30f;
};

struct RayHit {
  bool hit = false;
  float distance = 0.f;
  int triangle = -1;
  int material = -1;                                   // index into SceneMesh::materials
  Eigen::Vector3f normal_w = Eigen::Vector3f::Zero();  // unit geometric normal (either side)
};

enum class RayQuery { kSingle, kPacket16 };  // rtcIntersect1 per ray, or rtcIntersect16

class RayCaster {
 public:
  /// Builds the BVH. `embree_config` is Embree's device string (e.g. "threads=1").
  static Result<std::unique_ptr<RayCaster>> create(SceneMesh mesh,
                                                   const std::string& embree_config = "threads=1");
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// hits[i] for rays[i]; `hits` is resized.
  void intersect(const std::vector<WorldRay>& rays, std::vector<RayHit>* hits,
                 RayQuery query = RayQuery::kPacket16) const;
  RayHit intersect(const WorldRay& ray) const;

  const SceneMesh& mesh() const { return mesh_; }

 private:
  RayCaster() = default;
  void intersectPacket16(const WorldRay* rays, int n, RayHit* hits) const;
  RayHit makeHit(float tfar, unsigned prim, float ngx, float ngy, float ngz) const;

  SceneMesh mesh_;
  RTCDeviceTy* device_ = nullptr;
  RTCSceneTy* scene_ = nullptr;
};

}  // namespace omnilivo
