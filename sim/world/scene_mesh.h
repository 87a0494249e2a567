#pragma once
// SceneMesh: every visible MuJoCo geom as world-frame triangles (after mj_forward), each triangle
// tagged with its geom's surface material. Meshes use geom_xpos + geom_xmat * v; primitives are
// tessellated (scene_mesh_primitives.h); height fields give their top surface only (no side
// walls or base). This is what the LiDAR ray caster sees; it is a snapshot: rebuild it if geoms
// move. Checked against MuJoCo's own rendering pixel by pixel in tests/sim/sensors.

#include <array>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>
#include <Eigen/Core>

#include "estimator/core/status.h"

namespace omnilivo {

struct SurfaceMaterial {
  int geom_id = -1;
  Eigen::Vector3f rgb = Eigen::Vector3f::Constant(0.5f);  // mean surface colour, 0..1
  // Diffuse reflectivity for the LiDAR, 0..1: luminance of `rgb` (0.299 R + 0.587 G + 0.114 B).
  float reflectivity = 0.5f;
};

struct SceneMesh {
  std::vector<Eigen::Vector3f> vertices_w;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<int> triangle_material;      // index into `materials`, one per triangle
  std::vector<SurfaceMaterial> materials;  // one per included geom
  std::vector<int> skipped_geoms;          // geoms not included (hidden group, alpha 0, ...)
};

struct SceneMeshOptions {
  int sphere_slices = 64;  // around the axis; chord error r * (1 - cos(pi / slices))
  int sphere_stacks = 32;
  int cylinder_slices = 64;
  // MuJoCo planes with size 0 are infinite; they become squares of this half size.
  double infinite_plane_half_size_m = 200.0;
  // Geom groups to include; the renderer's defaults show groups 0, 1, 2 (mjvOption::geomgroup).
  std::array<bool, mjNGROUP> geom_groups{true, true, true, false, false, false};
  bool skip_transparent = true;  // skip geoms whose rgba alpha is 0
};

/// Colour of geom `g` as MuJoCo's renderer uses it: the geom rgba if it differs from the default
/// (0.5, 0.5, 0.5, 1) or there is no material, else the material rgba; times the mean texel of
/// the material's texture, if any.
Eigen::Vector4f geomColour(const mjModel* m, int g);

/// Builds the triangles of all included geoms from the current mjData poses.
Result<SceneMesh> buildSceneMesh(const mjModel* m, const mjData* d,
                                 const SceneMeshOptions& options = {});

}  // namespace omnilivo
