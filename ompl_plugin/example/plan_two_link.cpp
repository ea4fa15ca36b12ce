// plan_two_link: the paper's two-link problem planned by CDF-MPPI through
// OMPL's SimpleSetup, as an application that installed cdf_mppi would do it:
// it links cdf_mppi::cdf_mppi_ompl alone, and the planner is allocated by
// name, its fields found in the validity checker.
#include <cstdio>
#include <exception>

#include "TwoLinkSetup.h"
#include "cdf_mppi/ompl/PlannerRegistry.h"

int main() {
  try {
    const auto setup = twoLinkSetup();
    const ompl::base::PlannerPtr planner =
        cdf_mppi::planning::allocatePlanner("geometric::CDFMPPI", setup->getSpaceInformation());
    planner->params().setParam("temperature", "0.03");  // every knob is in the ParamSet
    setup->setPlanner(planner);
    const ompl::base::PlannerStatus status = setup->solve(5.0);
    std::printf("CDF-MPPI: %s, %u states, path length %.3f rad\n", status.asString().c_str(),
                setup->haveSolutionPath() ? setup->getSolutionPath().getStateCount() : 0u,
                setup->haveSolutionPath() ? setup->getSolutionPath().length() : 0.0);
    return status == ompl::base::PlannerStatus::EXACT_SOLUTION ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_two_link: %s\n", e.what());
    return 1;
  }
}
