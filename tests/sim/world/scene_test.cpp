// The MuJoCo scenes load, are set up for the simulator (rig mocap body, named lights, offscreen
// size, textured geometry), and every scenario's trajectory stays >= 0.3 m from every geom.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "sim/scenario/scenario_yaml.h"

namespace omnilivo {
namespace {

namespace fs = std::filesystem;

const fs::path kScenes = fs::path(OMNILIVO_SOURCE_DIR) / "scenes";

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

ModelPtr loadModel(const fs::path& xml, std::string* error) {
  char err[1000] = "";
  ModelPtr m(mj_loadXML(xml.string().c_str(), nullptr, err, sizeof(err)));
  if (!m) *error = err;
  return m;
}

std::vector<fs::path> filesIn(const fs::path& dir, const std::string& ext) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ext) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Scenes, EveryOneLoadsAndIsSetUpForTheSimulator) {
  const std::vector<fs::path> scenes = filesIn(kScenes, ".xml");
  ASSERT_GE(scenes.size(), 3u);
  for (const std::string name : {"corridor", "cupola", "construction"}) {
    EXPECT_TRUE(fs::exists(kScenes / (name + ".xml"))) << name;
  }
  for (const fs::path& xml : scenes) {
    SCOPED_TRACE(xml.string());
    std::string error;
    const ModelPtr m = loadModel(xml, &error);
    ASSERT_TRUE(m) << error;
    int planes = 0;
    for (int g = 0; g < m->ngeom; ++g) planes += m->geom_type[g] == mjGEOM_PLANE;
    std::cout << xml.filename().string() << ": nbody " << m->nbody << ", ngeom " << m->ngeom << " ("
              << planes << " planes, " << m->ngeom - planes << " meshes/primitives), "
              << "mesh triangles " << m->nmeshface << ", lights " << m->nlight << ", textures "
              << m->ntex << "\n";

    EXPECT_EQ(m->vis.global.offwidth, 1024);
    EXPECT_EQ(m->vis.global.offheight, 768);
    EXPECT_EQ(m->vis.headlight.active, 0);

    const int rig = mj_name2id(m.get(), mjOBJ_BODY, "rig");
    ASSERT_GE(rig, 0) << "no body named rig";
    EXPECT_GE(m->body_mocapid[rig], 0) << "rig is not a mocap body";
    EXPECT_EQ(m->body_geomnum[rig], 0) << "the rig must not carry geoms (the LiDAR would see them)";

    EXPECT_GE(mj_name2id(m.get(), mjOBJ_LIGHT, "light_main"), 0);
    EXPECT_GE(m->nlight, 3);
    EXPECT_LE(m->nlight, 8);  // OpenGL fixed-function limit
    for (int l = 0; l < m->nlight; ++l) {
      EXPECT_NE(mj_id2name(m.get(), mjOBJ_LIGHT, l), nullptr) << "unnamed light " << l;
    }
    // Gradients everywhere: every geom is textured (planes by texuniform, meshes by texcoords).
    for (int g = 0; g < m->ngeom; ++g) {
      const int mat = m->geom_matid[g];
      ASSERT_GE(mat, 0) << "geom " << g << " has no material";
      EXPECT_GE(m->mat_texid[mat], 0) << "geom " << g << " material has no texture";
      if (m->geom_type[g] == mjGEOM_MESH) {
        EXPECT_GE(m->mesh_texcoordadr[m->geom_dataid[g]], 0) << "mesh geom " << g;
      } else {
        EXPECT_EQ(m->geom_type[g], mjGEOM_PLANE) << "geom " << g << ": primitives other than "
                                                 << "planes map 2D textures as stripes";
        EXPECT_GT(m->geom_size[3 * g] * m->geom_size[3 * g + 1], 0.0) << "infinite plane " << g;
      }
    }
  }
}

// --- Point-to-geom distances (exact for planes, boxes, spheres, capsules, cylinders, meshes) ---

Eigen::Vector3d closest(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double geomDistance(const mjModel* m, const mjData* d, int g, const Eigen::Vector3d& p_w) {
  const Eigen::Map<const Eigen::Vector3d> x(d->geom_xpos + 3 * g);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
  const Eigen::Vector3d p = R.transpose() * (p_w - x);
  const double* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE: {
      const double dx = s[0] > 0 ? std::max(std::abs(p.x()) - s[0], 0.0) : 0.0;
      const double dy = s[1] > 0 ? std::max(std::abs(p.y()) - s[1], 0.0) : 0.0;
      return std::sqrt(dx * dx + dy * dy + p.z() * p.z());
    }
    case mjGEOM_BOX:
      return (p.cwiseAbs() - Eigen::Vector3d(s[0], s[1], s[2])).cwiseMax(0.0).norm();
    case mjGEOM_SPHERE:
      return std::max(p.norm() - s[0], 0.0);
    case mjGEOM_CAPSULE:
      return std::max(
          Eigen::Vector3d(p.x(), p.y(), p.z() - std::clamp(p.z(), -s[1], s[1])).norm() - s[0], 0.0);
    case mjGEOM_CYLINDER: {
      const double dr = std::max(std::hypot(p.x(), p.y()) - s[0], 0.0);
      const double dz = std::max(std::abs(p.z()) - s[1], 0.0);
      return std::hypot(dr, dz);
    }
    case mjGEOM_MESH: {
      const int id = m->geom_dataid[g];
      const float* v = m->mesh_vert + 3 * m->mesh_vertadr[id];
      const int* f = m->mesh_face + 3 * m->mesh_faceadr[id];
      double best = 1e30;
      for (int k = 0; k < m->mesh_facenum[id]; ++k) {
        const auto V = [&](int i) {
          return Eigen::Map<const Eigen::Vector3f>(v + 3 * f[3 * k + i]).cast<double>();
        };
        best = std::min(best, (closest(p, V(0), V(1), V(2)) - p).norm());
      }
      return best;
    }
    default:
      return std::max((p_w - x).norm() - m->geom_rbound[g], 0.0);  // conservative
  }
}

struct Clearance {
  double distance = 1e30;
  double t_s = 0.0;
  std::string geom;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
};

Clearance minClearance(const mjModel* m, const mjData* d, const SplineTrajectory& traj,
                       double t_end) {
  Clearance c;
  for (double t = traj.t_begin(); t <= t_end + 1e-9; t += 0.05) {
    const Eigen::Vector3d p = traj.State(t).p_w;
    for (int g = 0; g < m->ngeom; ++g) {
      const double rb = m->geom_rbound[g];
      if (rb > 0 &&
          (p - Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * g)).norm() - rb > c.distance) {
        continue;  // the bounding sphere is farther than the best so far
      }
      const double dist = geomDistance(m, d, g, p);
      if (dist < c.distance) {
        const char* name = mj_id2name(m, mjOBJ_GEOM, g);
        c = {dist, t, name ? name : "geom " + std::to_string(g), p};
      }
    }
  }
  return c;
}

TEST(Scenes, EveryScenarioTrajectoryKeepsClearOfTheGeometry) {
  const std::vector<fs::path> files = filesIn(kScenes / "scenarios", ".yaml");
  ASSERT_GE(files.size(), 4u);
  for (const fs::path& yaml : files) {
    SCOPED_TRACE(yaml.string());
    const Result<Scenario> s = loadScenarioYaml(yaml.string(), ScenarioSize::kFull);
    ASSERT_TRUE(s.ok()) << s.error();
    std::string error;
    const ModelPtr m = loadModel(s->scene, &error);
    ASSERT_TRUE(m) << error;
    const DataPtr d(mj_makeData(m.get()));
    mj_forward(m.get(), d.get());
    const Result<SplineTrajectory> traj = buildTrajectory(*s);
    ASSERT_TRUE(traj.ok()) << traj.error();
    const Clearance c = minClearance(m.get(), d.get(), *traj, s->duration_s());
    std::cout << s->name << ": minimum clearance " << c.distance << " m (t = " << c.t_s << " s, at "
              << c.p_w.transpose() << ", to " << c.geom << ")\n";
    EXPECT_GE(c.distance, 0.3) << "at t = " << c.t_s << " s, position " << c.p_w.transpose()
                               << ", geom " << c.geom;
  }
}

TEST(Scenes, ClearanceCheckCatchesAPathThroughAWall) {
  // The check must be able to fail: a straight walk out of the corridor through its side wall.
  std::string error;
  const ModelPtr m = loadModel(kScenes / "corridor.xml", &error);
  ASSERT_TRUE(m) << error;
  const DataPtr d(mj_makeData(m.get()));
  mj_forward(m.get(), d.get());
  const SplineTrajectory traj =
      SplineTrajectory::fromWaypoints({waypointFromYpr(0, Eigen::Vector3d(20, 0, 1.4), 0, 0, 0),
                                       waypointFromYpr(4, Eigen::Vector3d(20, 3, 1.4), 0, 0, 0)},
                                      0.05)
          .value();
  EXPECT_LT(minClearance(m.get(), d.get(), traj, 4.0).distance, 0.05);
}

}  // namespace
}  // namespace omnilivo
