// The error-state layout and the state's boxplus/boxminus (ARCHITECTURE.md, "Conventions").
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/core/state.h"
#include "tests/core/lie_test_util.h"

namespace omnilivo {
namespace {

TEST(StateLayout, BlocksAreOrderedContiguousAndNamed) {
  const StateLayout layout(3);
  EXPECT_EQ(layout.dim(), 18 + 3);
  EXPECT_EQ(layout.imuDim(), 18);
  const StateBlock blocks[] = {layout.rot(), layout.pos(), layout.vel(),
                               layout.bg(),  layout.ba(),  layout.grav()};
  int next = 0;
  for (const StateBlock& b : blocks) {
    EXPECT_EQ(b.offset, next);
    EXPECT_EQ(b.size, 3);
    next += b.size;
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(layout.tau(c).offset, next + c);
    EXPECT_EQ(layout.tau(c).size, 1);
  }
  EXPECT_EQ(layout.nameOf(0), "rot.x");
  EXPECT_EQ(layout.nameOf(5), "pos.z");
  EXPECT_EQ(layout.nameOf(17), "grav.z");
  EXPECT_EQ(layout.nameOf(20), "tau[2]");
  EXPECT_THROW(layout.tau(3), std::out_of_range);
}

NavState randomState(int num_cameras) {
  NavState x;
  x.R_w_b = *test::genRotation();
  for (Eigen::Vector3d* v : {&x.p_w, &x.v_w, &x.bg, &x.ba, &x.g_w}) {
    *v = Eigen::Vector3d(*test::genUniform(-10, 10), *test::genUniform(-10, 10),
                         *test::genUniform(-10, 10));
  }
  for (int c = 0; c < num_cameras; ++c) x.tau.push_back(*test::genUniform(0.1, 10));
  return x;
}

RC_GTEST_PROP(State, BoxminusInvertsBoxplus, ()) {
  const int n = *rc::gen::inRange(0, 7);
  const StateLayout layout(n);
  const NavState x = randomState(n);
  Eigen::VectorXd dx(layout.dim());
  for (int i = 0; i < dx.size(); ++i) dx(i) = *test::genUniform(-1, 1);
  const NavState y = boxplus(x, dx, layout);
  const Eigen::VectorXd back = boxminus(y, x, layout);
  RC_ASSERT((back - dx).norm() < 1e-9);
  // Only the rotation block acts on R; the other blocks add.
  RC_ASSERT((y.R_w_b - x.R_w_b * so3::exp(layout.rot().of(dx))).norm() < 1e-12);
  RC_ASSERT((y.p_w - x.p_w - layout.pos().of(dx)).norm() < 1e-12);
  for (int c = 0; c < n; ++c)
    RC_ASSERT(std::abs(y.tau[c] - x.tau[c] - dx(layout.tau(c).offset)) < 1e-12);
}

TEST(State, BoxplusRejectsWrongSizes) {
  const StateLayout layout(2);
  NavState x;
  x.tau = {1.0, 1.0};
  EXPECT_THROW(boxplus(x, Eigen::VectorXd::Zero(layout.dim() + 1), layout), std::invalid_argument);
  x.tau = {1.0};
  EXPECT_THROW(boxplus(x, Eigen::VectorXd::Zero(layout.dim()), layout), std::invalid_argument);
}

}  // namespace
}  // namespace omnilivo
