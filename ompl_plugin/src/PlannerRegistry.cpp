#include "cdf_mppi/ompl/PlannerRegistry.h"

#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <functional>
#include <map>
#include <memory>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/ompl/CdfMppiPlanner.h"

namespace cdf_mppi::planning {

namespace ob = ::ompl::base;
namespace og = ::ompl::geometric;

namespace {

template <class PlannerType>
ob::PlannerPtr make(const ob::SpaceInformationPtr& si) {
  return std::make_shared<PlannerType>(si);
}

const std::map<std::string, ob::PlannerAllocator>& registry() {
  static const std::map<std::string, ob::PlannerAllocator> planners = {
      {kCdfMppiPlannerName, make<CdfMppiPlanner>},
      {"geometric::RRT", make<og::RRT>},
      {"geometric::RRTConnect", make<og::RRTConnect>},
      {"geometric::RRTstar", make<og::RRTstar>},
      {"geometric::LazyRRT", make<og::LazyRRT>},
      {"geometric::BiTRRT", make<og::BiTRRT>},
      {"geometric::PRM", make<og::PRM>},
      {"geometric::PRMstar", make<og::PRMstar>},
      {"geometric::LazyPRM", make<og::LazyPRM>},
      // BIT* renames itself kBITstar on setup() in its default k-nearest mode.
      {"geometric::BITstar",
       [](const ob::SpaceInformationPtr& si) {
         return std::make_shared<og::BITstar>(si, "kBITstar");
       }},
      {"geometric::KPIECE1", make<og::KPIECE1>},
      {"geometric::BKPIECE1", make<og::BKPIECE1>},
      {"geometric::LBKPIECE1", make<og::LBKPIECE1>},
      {"geometric::EST", make<og::EST>},
      {"geometric::SBL", make<og::SBL>},
  };
  return planners;
}

const ob::PlannerAllocator& allocatorOf(const std::string& name) {
  const auto found = registry().find(name);
  if (found != registry().end()) return found->second;
  std::string known;
  for (const std::string& n : plannerNames())
    known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown planner '" + name + "' (" + known + ")");
}

}  // namespace

const std::vector<std::string>& plannerNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> all;
    for (const auto& entry : registry())
      all.push_back(entry.first);
    return all;
  }();
  return names;
}

ob::PlannerPtr allocatePlanner(const std::string& name, const ob::SpaceInformationPtr& si) {
  return allocatorOf(name)(si);
}

ob::PlannerAllocator plannerAllocator(const std::string& name) {
  return allocatorOf(name);
}

}  // namespace cdf_mppi::planning
