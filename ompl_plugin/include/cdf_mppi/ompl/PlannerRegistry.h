#pragma once

#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>
#include <string>
#include <vector>

namespace cdf_mppi::planning {

/// The name CdfMppiPlanner is allocated by, in the form MoveIt's
/// planner_configs give OMPL's planners.
inline constexpr const char* kCdfMppiPlannerName = "geometric::CDFMPPI";

/// Every name allocatePlanner knows: geometric::CDFMPPI and OMPL's geometric
/// planners that a benchmark puts beside it (geometric::RRT, RRTConnect,
/// PRM, RRTstar, BITstar, KPIECE1, ...).
const std::vector<std::string>& plannerNames();

/// A planner by name on `si`, with its defaults: what a program that picks
/// planners by name (a configuration file, ompl::tools::Benchmark) needs
/// from this library, and the only call it needs. CDF-MPPI takes its fields
/// from si's validity checker (a CdfStateValidityChecker). Throws Error
/// listing plannerNames() for another name.
::ompl::base::PlannerPtr allocatePlanner(const std::string& name,
                                         const ::ompl::base::SpaceInformationPtr& si);

/// allocatePlanner as an allocator for SimpleSetup::setPlannerAllocator or
/// Benchmark::addPlannerAllocator; the name is checked now.
::ompl::base::PlannerAllocator plannerAllocator(const std::string& name);

}  // namespace cdf_mppi::planning
