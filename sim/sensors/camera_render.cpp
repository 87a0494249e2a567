#include "sim/sensors/camera_render.h"

#include <GL/osmesa.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include <mujoco/mujoco.h>

namespace omnilivo {
namespace {
constexpr double kMaxRangeOfFar = 0.69;  // skybox at 0.7 zfar, see render()
}  // namespace

PinholeIntrinsics pinholeFromCalib(const CameraCalib& calib) {
  PinholeIntrinsics K;
  K.width = calib.width;
  K.height = calib.height;
  K.fx = calib.fx;
  K.fy = calib.fy;
  K.cx = calib.cx;
  K.cy = calib.cy;
  return K;
}

PinholeIntrinsics pinholeFromFovy(int width, int height, double fovy_deg) {
  PinholeIntrinsics K;
  K.width = width;
  K.height = height;
  K.fx = K.fy = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180.0);
  K.cx = 0.5 * (width - 1);
  K.cy = 0.5 * (height - 1);
  return K;
}

struct CameraRenderer::Impl {
  OSMesaContext gl = nullptr;
  std::vector<unsigned char> gl_buffer;  // OSMesa's window buffer (unused: we draw offscreen)
  int gl_width = 0, gl_height = 0;
  mjvScene scene;
  mjvOption option;
  mjvPerturb perturb;
  mjrContext context;
  bool scene_made = false, context_made = false;
  std::vector<unsigned char> rgb_buffer;
  std::vector<float> depth_buffer;

  bool makeCurrent() {
    return OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, gl_width, gl_height) != 0;
  }
};

CameraRenderer::CameraRenderer(MujocoWorld* world, const CameraRendererConfig& config)
    : world_(world), config_(config), impl_(new Impl) {}

CameraRenderer::~CameraRenderer() {
  if (impl_->gl != nullptr && impl_->makeCurrent()) {
    if (impl_->context_made) mjr_freeContext(&impl_->context);
  }
  if (impl_->scene_made) mjv_freeScene(&impl_->scene);
  if (impl_->gl != nullptr) OSMesaDestroyContext(impl_->gl);
}

Result<std::unique_ptr<CameraRenderer>> CameraRenderer::create(MujocoWorld* world,
                                                               const CameraRendererConfig& c) {
  if (world == nullptr) return Error{"camera renderer: no world"};
  if (!(c.znear_m > 0) || !(c.zfar_m > c.znear_m) || !std::isfinite(c.zfar_m)) {
    return Error{"camera renderer: need 0 < znear_m < zfar_m (finite)"};
  }
  if (c.lp_num_threads > 0) {
    setenv("LP_NUM_THREADS", std::to_string(c.lp_num_threads).c_str(), /*overwrite=*/0);
  }
  mjModel* m = world->mutable_model();
  if (c.msaa_samples >= 0) m->vis.quality.offsamples = c.msaa_samples;
  if (c.min_offscreen_width > m->vis.global.offwidth) {
    m->vis.global.offwidth = c.min_offscreen_width;
  }
  if (c.min_offscreen_height > m->vis.global.offheight) {
    m->vis.global.offheight = c.min_offscreen_height;
  }

  std::unique_ptr<CameraRenderer> r(new CameraRenderer(world, c));
  Impl& im = *r->impl_;
  im.gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (im.gl == nullptr) return Error{"camera renderer: OSMesaCreateContextExt failed"};
  im.gl_width = std::max(1, m->vis.global.offwidth);
  im.gl_height = std::max(1, m->vis.global.offheight);
  im.gl_buffer.assign(static_cast<size_t>(im.gl_width) * im.gl_height * 4, 0);
  if (!im.makeCurrent()) return Error{"camera renderer: OSMesaMakeCurrent failed"};

  mjv_defaultScene(&im.scene);
  mjv_makeScene(m, &im.scene, std::max(1000, 2 * m->ngeom + 100));
  im.scene_made = true;
  mjv_defaultOption(&im.option);
  for (int g = 0; g < mjNGROUP; ++g) im.option.sitegroup[g] = 0;  // sensors see geoms only
  mjv_defaultPerturb(&im.perturb);
  mjr_defaultContext(&im.context);
  mjr_makeContext(m, &im.context, mjFONTSCALE_100);
  im.context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &im.context);
  if (im.context.currentBuffer != mjFB_OFFSCREEN) {
    return Error{"camera renderer: scene '" + world->path() +
                 "': offscreen framebuffer not available (offwidth/offheight 0?)"};
  }
  return r;
}

int CameraRenderer::offscreen_width() const { return impl_->context.offWidth; }
int CameraRenderer::offscreen_height() const { return impl_->context.offHeight; }

Status CameraRenderer::checkIntrinsics(const PinholeIntrinsics& K) const {
  if (K.width <= 0 || K.height <= 0) {
    return Error{"camera renderer: image size " + std::to_string(K.width) + "x" +
                 std::to_string(K.height) + " must be positive"};
  }
  if (K.width > offscreen_width() || K.height > offscreen_height()) {
    return Error{"camera renderer: image " + std::to_string(K.width) + "x" +
                 std::to_string(K.height) + " does not fit the offscreen buffer " +
                 std::to_string(offscreen_width()) + "x" + std::to_string(offscreen_height()) +
                 " of scene '" + world_->path() +
                 "': raise <visual><global offwidth=.. offheight=..> or "
                 "CameraRendererConfig::min_offscreen_width/height"};
  }
  if (!std::isfinite(K.fx) || !std::isfinite(K.fy) || K.fx <= 0 || K.fy <= 0 ||
      !std::isfinite(K.cx) || !std::isfinite(K.cy)) {
    return Error{"camera renderer: intrinsics must be finite with fx, fy > 0"};
  }
  if (std::abs(K.fx - K.fy) > 1e-9 * K.fy) {
    return Error{"camera renderer: MuJoCo renders square pixels only; fx (" + std::to_string(K.fx) +
                 ") must equal fy (" + std::to_string(K.fy) + ")"};
  }
  return Status::success();
}

Result<RenderedView> CameraRenderer::render(const PinholeIntrinsics& K,
                                            const Eigen::Isometry3d& T_w_c, bool with_depth) {
  if (Status s = checkIntrinsics(K); !s.ok()) return Error{s.error()};
  if (!T_w_c.matrix().allFinite()) return Error{"camera renderer: non-finite camera pose"};
  Impl& im = *impl_;
  if (!im.makeCurrent()) return Error{"camera renderer: OSMesaMakeCurrent failed"};
  mjr_setBuffer(mjFB_OFFSCREEN, &im.context);
  const mjModel* m = world_->model();
  mjData* d = world_->mutable_data();

  im.scene.ngeom = 0;
  mjv_addGeoms(m, d, &im.option, &im.perturb, mjCAT_STATIC | mjCAT_DYNAMIC, &im.scene);
  if (m->nskin > 0) mjv_updateSkin(m, d, &im.scene);

  // OpenCV camera (x right, y down, z forward) -> GL camera (looks along -Z, +Y up).
  const Eigen::Vector3d pos = T_w_c.translation();
  const Eigen::Vector3d forward = T_w_c.linear().col(2).normalized();
  const Eigen::Vector3d up = -T_w_c.linear().col(1).normalized();
  const double n = config_.znear_m, f = config_.zfar_m;
  mjvGLCamera cam;
  for (int k = 0; k < 3; ++k) {
    cam.pos[k] = static_cast<float>(pos[k]);
    cam.forward[k] = static_cast<float>(forward[k]);
    cam.up[k] = static_cast<float>(up[k]);
  }
  cam.frustum_near = static_cast<float>(n);
  cam.frustum_far = static_cast<float>(f);
  cam.frustum_top = static_cast<float>((K.cy + 0.5) * n / K.fy);
  cam.frustum_bottom = static_cast<float>((K.cy + 0.5 - K.height) * n / K.fy);
  cam.frustum_center = static_cast<float>((0.5 * K.width - (K.cx + 0.5)) * n / K.fx);
  im.scene.camera[0] = cam;
  im.scene.camera[1] = cam;
  im.scene.stereo = mjSTEREO_NONE;
  mjv_makeLights(m, d, &im.scene);  // after the camera: the headlight follows it

  const mjrRect viewport{0, 0, K.width, K.height};
  mjr_render(viewport, &im.scene, &im.context);
  const size_t npix = static_cast<size_t>(K.width) * K.height;
  im.rgb_buffer.resize(3 * npix);
  im.depth_buffer.resize(with_depth ? npix : 0);
  mjr_readPixels(im.rgb_buffer.data(), with_depth ? im.depth_buffer.data() : nullptr, viewport,
                 &im.context);

  RenderedView view;
  view.rgb.create(K.height, K.width, CV_8UC3);
  for (int r = 0; r < K.height; ++r) {  // GL rows are bottom-up
    std::copy_n(im.rgb_buffer.data() + 3 * static_cast<size_t>(K.height - 1 - r) * K.width,
                3 * K.width, view.rgb.ptr<unsigned char>(r));
  }
  if (with_depth) {
    view.depth.create(K.height, K.width, CV_32FC1);
    const double k = 1.0 - n / f;
    // MuJoCo draws the skybox as a cylinder of radius and half-height 0.7 zfar around the
    // camera, so everything at range >= 0.7 zfar is sky (or hidden by it): depth 0 there.
    const double max_range2 = std::pow(kMaxRangeOfFar * f, 2);
    for (int r = 0; r < K.height; ++r) {
      const float* src = im.depth_buffer.data() + static_cast<size_t>(K.height - 1 - r) * K.width;
      float* dst = view.depth.ptr<float>(r);
      const double y = (r - K.cy) / K.fy;
      for (int c = 0; c < K.width; ++c) {
        const double zb = src[c];
        if (zb >= 1.0) {
          dst[c] = 0.f;
          continue;
        }
        const double z = n / (1.0 - zb * k);  // DEPENDENCIES.md
        const double x = (c - K.cx) / K.fx;
        dst[c] = z * z * (1.0 + x * x + y * y) < max_range2 ? static_cast<float>(z) : 0.f;
      }
    }
  }
  return view;
}

}  // namespace omnilivo
