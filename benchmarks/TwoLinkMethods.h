#pragma once
// The two-link experiment's methods, configured once for every program that
// runs them (bench_two_link's table, plot_two_link's figure), so that a
// picture always shows the controllers the table measured.

#include <memory>
#include <string>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/control/Controller.h"
#include "cdf_mppi/control/Episode.h"
#include "cdf_mppi/control/OneStepMppi.h"
#include "cdf_mppi/robot/RobotModel.h"
#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi::bench {

/// Table `tab:hyper2d`, "Ours", but for two values: the temperature (the
/// paper's beta = 1 is too hot for costs in radians) and the covariance
/// floor of docs/design.md (the paper has none). bench_two_link's `cdf_mppi`.
OneStepMppi::Parameters tunedOneStep(double temperature);

/// Table `tab:hyper2d`, "Ours", exactly: beta = 1, no floor (`cdf_mppi_paper`).
OneStepMppi::Parameters paperOneStep();

/// The authors' code: hinge on theta_1, degrees with weights 2000 / 1000,
/// exp(-(C - min C)), the weighted mean applied.
OneStepMppi::Parameters authorsCodeOneStep();

/// What the two-link methods run on: the paper's arm, its two circles and
/// their exact grid CDF.
struct Setup {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const DistanceField> field;
  Scene scene;
  double temperature = 0.03;  ///< beta of cdf_mppi
};

/// Loads robots/two_link, makes twoLinkScene() and its GridCdf with
/// `resolution` nodes per joint (seconds at 1024). The temperature is
/// bench_two_link's default, chosen on seeds 1000 and 2000 (README).
Setup twoLinkSetup(int resolution, double temperature = 0.03);

/// How bench_two_link referees an episode: allow_range 0.1 rad, 1000 steps.
EpisodeOptions twoLinkEpisodeOptions();

/// The exact checker over the setup's circles: the judge of every episode.
std::unique_ptr<CollisionChecker> makeJudge(const Setup& setup);

/// A fresh controller of `method`: cdf_mppi, cdf_mppi_paper,
/// cdf_mppi_authors, random_sampling, mppi_original, mppi_original_code_stay
/// or qp_ipopt. Throws Error on any other name.
std::unique_ptr<Controller> makeController(const std::string& method, const Setup& setup);

}  // namespace cdf_mppi::bench
