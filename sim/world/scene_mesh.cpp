#include "sim/world/scene_mesh.h"

#include "sim/world/scene_mesh_primitives.h"

namespace omnilivo {
namespace {

Eigen::Vector3f textureMean(const mjModel* m, int tex) {
  const int64_t n = static_cast<int64_t>(m->tex_width[tex]) * m->tex_height[tex];
  if (n <= 0) return Eigen::Vector3f::Ones();
  const mjtByte* rgb = m->tex_rgb + m->tex_adr[tex];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int64_t i = 0; i < n; ++i) {
    sum += Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
  }
  return (sum / (255.0 * static_cast<double>(n))).cast<float>();
}

Result<LocalMesh> geomLocalMesh(const mjModel* m, int g, const SceneMeshOptions& o) {
  const mjtNum* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE: {
      const double inf = o.infinite_plane_half_size_m;
      return tessellatePlane(s[0] > 0 ? s[0] : inf, s[1] > 0 ? s[1] : inf);
    }
    case mjGEOM_BOX:
      return tessellateBox(Eigen::Vector3d(s[0], s[1], s[2]));
    case mjGEOM_SPHERE:
      return tessellateEllipsoid(Eigen::Vector3d::Constant(s[0]), o.sphere_slices, o.sphere_stacks);
    case mjGEOM_ELLIPSOID:
      return tessellateEllipsoid(Eigen::Vector3d(s[0], s[1], s[2]), o.sphere_slices,
                                 o.sphere_stacks);
    case mjGEOM_CYLINDER:
      return tessellateCylinder(s[0], s[1], o.cylinder_slices);
    case mjGEOM_CAPSULE:
      return tessellateCapsule(s[0], s[1], o.cylinder_slices, o.sphere_stacks);
    case mjGEOM_HFIELD: {
      const int h = m->geom_dataid[g];
      if (h < 0 || h >= m->nhfield) return Error{"hfield geom without height field"};
      const mjtNum* hs = m->hfield_size + 4 * h;
      return tessellateHeightField(m->hfield_data + m->hfield_adr[h], m->hfield_nrow[h],
                                   m->hfield_ncol[h], hs[0], hs[1], hs[2]);
    }
    case mjGEOM_MESH: {
      const int id = m->geom_dataid[g];
      if (id < 0 || id >= m->nmesh) return Error{"mesh geom without mesh"};
      LocalMesh mesh;
      const int vadr = m->mesh_vertadr[id], nv = m->mesh_vertnum[id];
      const int fadr = m->mesh_faceadr[id], nf = m->mesh_facenum[id];
      for (int i = 0; i < nv; ++i) {
        const float* v = m->mesh_vert + 3 * (vadr + i);
        mesh.vertices.emplace_back(v[0], v[1], v[2]);
      }
      for (int f = 0; f < nf; ++f) {
        const int* t = m->mesh_face + 3 * (fadr + f);
        if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= nv || t[1] >= nv || t[2] >= nv) {
          return Error{"mesh face index out of range"};
        }
        mesh.triangles.emplace_back(t[0], t[1], t[2]);
      }
      return mesh;
    }
    default:
      return Error{"unsupported geom type " + std::to_string(m->geom_type[g])};
  }
}

}  // namespace

Eigen::Vector4f geomColour(const mjModel* m, int g) {
  const float* geom_rgba = m->geom_rgba + 4 * g;
  const int mat = m->geom_matid[g];
  const bool geom_rgba_is_default =
      geom_rgba[0] == 0.5f && geom_rgba[1] == 0.5f && geom_rgba[2] == 0.5f && geom_rgba[3] == 1.0f;
  Eigen::Vector4f rgba(geom_rgba[0], geom_rgba[1], geom_rgba[2], geom_rgba[3]);
  if (mat >= 0 && geom_rgba_is_default) {
    const float* mr = m->mat_rgba + 4 * mat;
    rgba = Eigen::Vector4f(mr[0], mr[1], mr[2], mr[3]);
  }
  if (mat >= 0 && m->mat_texid[mat] >= 0) {
    rgba.head<3>() = rgba.head<3>().cwiseProduct(textureMean(m, m->mat_texid[mat]));
  }
  return rgba;
}

Result<SceneMesh> buildSceneMesh(const mjModel* m, const mjData* d,
                                 const SceneMeshOptions& options) {
  SceneMesh out;
  for (int g = 0; g < m->ngeom; ++g) {
    const int group = m->geom_group[g];
    const bool group_on = group >= 0 && group < mjNGROUP && options.geom_groups[group];
    const Eigen::Vector4f rgba = geomColour(m, g);
    if (!group_on || (options.skip_transparent && rgba[3] <= 0.f)) {
      out.skipped_geoms.push_back(g);
      continue;
    }
    Result<LocalMesh> local = geomLocalMesh(m, g, options);
    if (!local.ok()) {
      const char* name = m->names + m->name_geomadr[g];
      return Error{"geom " + std::to_string(g) + " '" + name + "': " + local.error()};
    }
    SurfaceMaterial material;
    material.geom_id = g;
    material.rgb = rgba.head<3>().cwiseMax(0.f).cwiseMin(1.f);
    material.reflectivity =
        0.299f * material.rgb[0] + 0.587f * material.rgb[1] + 0.114f * material.rgb[2];
    const int material_id = static_cast<int>(out.materials.size());
    out.materials.push_back(material);

    Eigen::Matrix3d R_w_g;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R_w_g(r, c) = d->geom_xmat[9 * g + 3 * r + c];
    }
    const Eigen::Vector3d p_w_g(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1],
                                d->geom_xpos[3 * g + 2]);
    const int base = static_cast<int>(out.vertices_w.size());
    for (const auto& v : local->vertices)
      out.vertices_w.push_back((p_w_g + R_w_g * v).cast<float>());
    for (const auto& t : local->triangles) {
      out.triangles.push_back(t + Eigen::Vector3i::Constant(base));
      out.triangle_material.push_back(material_id);
    }
  }
  return out;
}

}  // namespace omnilivo
