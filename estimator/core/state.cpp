#include "estimator/core/state.h"

#include <stdexcept>

#include "estimator/core/so3.h"

namespace omnilivo {

StateLayout::StateLayout(int num_cameras) {
  int next = 0;
  auto take = [&next](int size) {
    StateBlock b{next, size};
    next += size;
    return b;
  };
  rot_ = take(3);
  pos_ = take(3);
  vel_ = take(3);
  bg_ = take(3);
  ba_ = take(3);
  grav_ = take(3);
  for (int c = 0; c < num_cameras; ++c) tau_.push_back(take(1));
  dim_ = next;
}

std::string StateLayout::nameOf(int i) const {
  static const char* kAxis[3] = {"x", "y", "z"};
  const std::pair<const StateBlock*, const char*> blocks[] = {
      {&rot_, "rot"}, {&pos_, "pos"}, {&vel_, "vel"}, {&bg_, "bg"}, {&ba_, "ba"}, {&grav_, "grav"}};
  for (const auto& [b, name] : blocks) {
    if (i >= b->offset && i < b->offset + b->size) {
      return std::string(name) + "." + kAxis[i - b->offset];
    }
  }
  for (int c = 0; c < numCameras(); ++c) {
    if (i == tau_[c].offset) return "tau[" + std::to_string(c) + "]";
  }
  return "?";
}

NavState boxplus(const NavState& x, const Eigen::VectorXd& dx, const StateLayout& layout) {
  if (dx.size() != layout.dim() || static_cast<int>(x.tau.size()) != layout.numCameras()) {
    throw std::invalid_argument("boxplus: error-state size does not match the layout");
  }
  NavState y = x;
  y.R_w_b = so3::boxplus(x.R_w_b, layout.rot().of(dx));
  y.p_w += layout.pos().of(dx);
  y.v_w += layout.vel().of(dx);
  y.bg += layout.bg().of(dx);
  y.ba += layout.ba().of(dx);
  y.g_w += layout.grav().of(dx);
  for (int c = 0; c < layout.numCameras(); ++c) y.tau[c] += dx(layout.tau(c).offset);
  return y;
}

Eigen::VectorXd boxminus(const NavState& a, const NavState& b, const StateLayout& layout) {
  Eigen::VectorXd dx(layout.dim());
  layout.rot().of(dx) = so3::boxminus(a.R_w_b, b.R_w_b);
  layout.pos().of(dx) = a.p_w - b.p_w;
  layout.vel().of(dx) = a.v_w - b.v_w;
  layout.bg().of(dx) = a.bg - b.bg;
  layout.ba().of(dx) = a.ba - b.ba;
  layout.grav().of(dx) = a.g_w - b.g_w;
  for (int c = 0; c < layout.numCameras(); ++c) dx(layout.tau(c).offset) = a.tau[c] - b.tau[c];
  return dx;
}

}  // namespace omnilivo
