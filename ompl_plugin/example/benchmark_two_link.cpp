// benchmark_two_link: CDF-MPPI beside OMPL's RRTConnect in ompl::tools::Benchmark,
// both allocated by name, as a user's own benchmark program would do it.
// Writes two_link.log for ompl_benchmark_statistics.
#include <ompl/tools/benchmark/Benchmark.h>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "TwoLinkSetup.h"
#include "cdf_mppi/ompl/PlannerRegistry.h"

int main(int argc, char** argv) {
  try {
    const auto setup = twoLinkSetup();
    ompl::tools::Benchmark benchmark(*setup, "two_link");
    for (const char* name : {"geometric::CDFMPPI", "geometric::RRTConnect"})
      benchmark.addPlannerAllocator(cdf_mppi::planning::plannerAllocator(name));
    ompl::tools::Benchmark::Request request(5.0, 4096.0, argc > 1 ? std::atoi(argv[1]) : 10);
    request.displayProgress = false;
    benchmark.benchmark(request);
    benchmark.saveResultsToFile("two_link.log");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "benchmark_two_link: %s\n", e.what());
    return 1;
  }
}
