#pragma once
// The filter state on its manifold and the layout of its error state (ARCHITECTURE.md,
// "Conventions"): ordered typed blocks dθ, dp, dv, dbg, dba, dg, then one dτ_c per camera.
// Every update names the blocks it touches through StateLayout; nothing hard-codes an index.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace omnilivo {

/// One block of the error state: where it starts in the error vector and how wide it is.
struct StateBlock {
  int offset = 0;
  int size = 0;
  template <typename Derived>
  auto of(Eigen::MatrixBase<Derived>& v) const {
    return v.segment(offset, size);
  }
  template <typename Derived>
  auto of(const Eigen::MatrixBase<Derived>& v) const {
    return v.segment(offset, size);
  }
};

/// Error-state layout for a rig with `num_cameras` cameras.
class StateLayout {
 public:
  explicit StateLayout(int num_cameras = 0);

  int dim() const { return dim_; }
  int numCameras() const { return static_cast<int>(tau_.size()); }

  const StateBlock& rot() const { return rot_; }    // dθ (right perturbation of R_w_b)
  const StateBlock& pos() const { return pos_; }    // dp_w
  const StateBlock& vel() const { return vel_; }    // dv_w
  const StateBlock& bg() const { return bg_; }      // d b_g
  const StateBlock& ba() const { return ba_; }      // d b_a
  const StateBlock& grav() const { return grav_; }  // d g_w
  const StateBlock& tau(int cam) const { return tau_.at(cam); }  // d τ_cam (inverse exposure)

  /// The first dimension after the IMU blocks (where the per-camera exposure blocks start).
  int imuDim() const { return grav_.offset + grav_.size; }

  /// Human-readable name of error-state dimension i, e.g. "rot.x", "tau[2]".
  std::string nameOf(int i) const;

 private:
  StateBlock rot_, pos_, vel_, bg_, ba_, grav_;
  std::vector<StateBlock> tau_;
  int dim_ = 0;
};

/// The nominal state x (paper: x̂). τ_c is the inverse exposure time of camera c (Eq. 9-10).
struct NavState {
  int64_t t_ns = 0;
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  Eigen::Vector3d g_w{0.0, 0.0, -9.81};
  std::vector<double> tau;  // one per camera
};

/// x ⊞ δx: R ← R·Exp(δθ), the vector blocks add.
NavState boxplus(const NavState& x, const Eigen::VectorXd& dx, const StateLayout& layout);
/// a ⊟ b: the δx with b ⊞ δx = a.
Eigen::VectorXd boxminus(const NavState& a, const NavState& b, const StateLayout& layout);

}  // namespace omnilivo
