#include "sim/world/scene_mesh_primitives.h"

#include <algorithm>
#include <cmath>

namespace omnilivo {
namespace {

void addQuad(LocalMesh* m, int a, int b, int c, int d) {  // a-b-c-d counter-clockwise
  m->triangles.emplace_back(a, b, c);
  m->triangles.emplace_back(a, c, d);
}

// Surface of revolution around z from a profile (rho_k, z_k), k = 0..K-1 from bottom to top.
// Profile points with rho == 0 become single pole vertices.
LocalMesh revolve(const std::vector<Eigen::Vector2d>& profile, int slices) {
  LocalMesh m;
  std::vector<std::vector<int>> ring_ids;
  for (const auto& pz : profile) {
    std::vector<int> ids;
    if (pz.x() <= 0.0) {
      ids.assign(slices, static_cast<int>(m.vertices.size()));
      m.vertices.emplace_back(0.0, 0.0, pz.y());
    } else {
      for (int s = 0; s < slices; ++s) {
        const double phi = 2.0 * M_PI * s / slices;
        ids.push_back(static_cast<int>(m.vertices.size()));
        m.vertices.emplace_back(pz.x() * std::cos(phi), pz.x() * std::sin(phi), pz.y());
      }
    }
    ring_ids.push_back(ids);
  }
  for (size_t k = 0; k + 1 < ring_ids.size(); ++k) {
    const auto& lo = ring_ids[k];
    const auto& hi = ring_ids[k + 1];
    for (int s = 0; s < slices; ++s) {
      const int s1 = (s + 1) % slices;
      // Outward normal for a profile going up: (lo[s], lo[s1], hi[s1], hi[s]).
      if (lo[s] != lo[s1]) m.triangles.emplace_back(lo[s], lo[s1], hi[s1]);
      if (hi[s] != hi[s1]) m.triangles.emplace_back(lo[s], hi[s1], hi[s]);
    }
  }
  return m;
}

}  // namespace

LocalMesh tessellatePlane(double half_x, double half_y) {
  LocalMesh m;
  m.vertices = {
      {-half_x, -half_y, 0}, {half_x, -half_y, 0}, {half_x, half_y, 0}, {-half_x, half_y, 0}};
  addQuad(&m, 0, 1, 2, 3);
  return m;
}

LocalMesh tessellateBox(const Eigen::Vector3d& h) {
  LocalMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z());
  }
  addQuad(&m, 0, 2, 3, 1);  // -z
  addQuad(&m, 4, 5, 7, 6);  // +z
  addQuad(&m, 0, 1, 5, 4);  // -y
  addQuad(&m, 2, 6, 7, 3);  // +y
  addQuad(&m, 0, 4, 6, 2);  // -x
  addQuad(&m, 1, 3, 7, 5);  // +x
  return m;
}

LocalMesh tessellateEllipsoid(const Eigen::Vector3d& radii, int slices, int stacks) {
  slices = std::max(slices, 3);
  stacks = std::max(stacks, 2);
  std::vector<Eigen::Vector2d> profile;
  for (int k = 0; k <= stacks; ++k) {
    const double theta = M_PI * k / stacks;  // 0 = south pole
    profile.emplace_back(k == 0 || k == stacks ? 0.0 : std::sin(theta), -std::cos(theta));
  }
  LocalMesh m = revolve(profile, slices);
  for (auto& v : m.vertices) v = v.cwiseProduct(radii);
  return m;
}

LocalMesh tessellateCylinder(double radius, double half_length, int slices) {
  return revolve(
      {{0.0, -half_length}, {radius, -half_length}, {radius, half_length}, {0.0, half_length}},
      std::max(slices, 3));
}

LocalMesh tessellateCapsule(double radius, double half_length, int slices, int stacks) {
  const int half_stacks = std::max(stacks / 2, 1);
  std::vector<Eigen::Vector2d> profile;
  for (int k = 0; k <= half_stacks; ++k) {  // bottom hemisphere, pole to equator
    const double theta = 0.5 * M_PI * k / half_stacks;
    profile.emplace_back(k == 0 ? 0.0 : radius * std::sin(theta),
                         -half_length - radius * std::cos(theta));
  }
  for (int k = half_stacks; k >= 0; --k) {  // top hemisphere, equator to pole
    const double theta = 0.5 * M_PI * k / half_stacks;
    profile.emplace_back(k == 0 ? 0.0 : radius * std::sin(theta),
                         half_length + radius * std::cos(theta));
  }
  return revolve(profile, std::max(slices, 3));
}

LocalMesh tessellateHeightField(const float* elevation, int nrow, int ncol, double half_x,
                                double half_y, double z_scale) {
  LocalMesh m;
  if (nrow < 2 || ncol < 2 || elevation == nullptr) return m;
  for (int r = 0; r < nrow; ++r) {
    for (int c = 0; c < ncol; ++c) {
      m.vertices.emplace_back(half_x * (2.0 * c / (ncol - 1) - 1.0),
                              half_y * (2.0 * r / (nrow - 1) - 1.0),
                              z_scale * elevation[r * ncol + c]);
    }
  }
  for (int r = 0; r + 1 < nrow; ++r) {
    for (int c = 0; c + 1 < ncol; ++c) {
      const int a = r * ncol + c;
      addQuad(&m, a, a + 1, a + 1 + ncol, a + ncol);
    }
  }
  return m;
}

}  // namespace omnilivo
