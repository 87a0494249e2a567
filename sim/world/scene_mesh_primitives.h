#pragma once
// Tessellation of MuJoCo's primitive geoms in the geom's own frame (MuJoCo size conventions:
// box half-extents, sphere radius, capsule/cylinder radius + half-length along z, ellipsoid radii,
// plane half-extents in xy with +z normal). Vertices of curved shapes lie on the true surface, so
// the chord error of a sphere of radius r with n slices is r * (1 - cos(pi / n)).

#include <vector>

#include <Eigen/Core>

namespace omnilivo {

struct LocalMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
};

LocalMesh tessellatePlane(double half_x, double half_y);
LocalMesh tessellateBox(const Eigen::Vector3d& half_extents);
/// Ellipsoid with radii (a, b, c); a sphere is (r, r, r). `slices` around z, `stacks` pole-to-pole.
LocalMesh tessellateEllipsoid(const Eigen::Vector3d& radii, int slices, int stacks);
/// Cylinder of radius r from z = -half_length to +half_length, with both caps.
LocalMesh tessellateCylinder(double radius, double half_length, int slices);
/// Capsule: cylinder of radius r and half-length h plus two hemispherical caps.
LocalMesh tessellateCapsule(double radius, double half_length, int slices, int stacks);
/// Height field top surface: a grid of nrow x ncol elevations (row-major, row index along y),
/// spanning [-half_x, half_x] x [-half_y, half_y], z = elevation[r * ncol + c] * z_scale.
LocalMesh tessellateHeightField(const float* elevation, int nrow, int ncol, double half_x,
                                double half_y, double z_scale);

}  // namespace omnilivo
