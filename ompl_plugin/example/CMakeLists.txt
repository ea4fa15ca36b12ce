# Plans with CDF-MPPI through OMPL against an installed cdf_mppi package:
#   cmake --install build --prefix /opt/cdf_mppi
#   cmake -S ompl_plugin/example -B build-example -DCMAKE_PREFIX_PATH=/opt/cdf_mppi
#   cmake --build build-example && build-example/plan_two_link
cmake_minimum_required(VERSION 3.16)
project(cdf_mppi_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(cdf_mppi 0.1 REQUIRED)

add_executable(plan_two_link plan_two_link.cpp)
target_link_libraries(plan_two_link PRIVATE cdf_mppi::cdf_mppi)
