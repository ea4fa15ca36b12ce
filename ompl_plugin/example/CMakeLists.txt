# An OMPL application against an installed cdf_mppi package, linking the
# plugin alone (no IPOPT, no experiments):
#   cmake --install build --prefix /opt/cdf_mppi
#   cmake -S ompl_plugin/example -B build-example -DCMAKE_PREFIX_PATH=/opt/cdf_mppi
#   cmake --build build-example && build-example/plan_two_link && build-example/benchmark_two_link
cmake_minimum_required(VERSION 3.16)
project(cdf_mppi_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(cdf_mppi 0.1 REQUIRED)

foreach(program plan_two_link benchmark_two_link)
  add_executable(${program} ${program}.cpp)
  target_link_libraries(${program} PRIVATE cdf_mppi::cdf_mppi_ompl)
endforeach()
