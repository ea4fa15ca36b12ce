#include "cdf_mppi/scene/Scenarios.h"

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

Scene twoLinkScene() {
  return Scene({Obstacle::sphere("circle_1", Eigen::Vector3d(2.3, -2.3, 0.0), 0.3),
                Obstacle::sphere("circle_2", Eigen::Vector3d(0.0, 2.45, 0.0), 0.3)});
}

Eigen::Vector2d twoLinkPaperStart() { return {2.1, 1.2}; }

Eigen::Vector2d twoLinkPaperGoal(int which) {
  if (which == 0) return {-2.1, -0.9};
  if (which == 1) return {-0.5, 0.0};
  throw Error("the paper's two-link experiment has goals 0 and 1");
}

}  // namespace cdf_mppi
