#pragma once

#include <Eigen/Core>

#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// The paper's 2-DoF experiment: two circles of radius 0.3 at (2.3, -2.3) and
/// (0, 2.45), as balls in the arm's plane.
Scene twoLinkScene();

/// The paper's start (2.1, 1.2) and goals (-2.1, -0.9), (-0.5, 0) for Figure 3.
Eigen::Vector2d twoLinkPaperStart();
Eigen::Vector2d twoLinkPaperGoal(int which);

}  // namespace cdf_mppi
