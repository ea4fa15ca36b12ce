function(cdf_mppi_program name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cdf_mppi_experiments Boost::program_options nlohmann_json::nlohmann_json)
endfunction()


# SvgCanvas writes the figures of docs/; its colour maps are PNGs deflated by zlib.
find_package(ZLIB REQUIRED)
add_library(cdf_mppi_bench STATIC TrialRunner.cpp ProgramSupport.cpp TwoLinkMethods.cpp SvgCanvas.cpp)
target_link_libraries(cdf_mppi_bench PUBLIC cdf_mppi_experiments Boost::program_options nlohmann_json::nlohmann_json)
target_link_libraries(cdf_mppi_bench PRIVATE ZLIB::ZLIB)

function(cdf_mppi_benchmark name)
  cdf_mppi_program(${name})
  target_link_libraries(${name} PRIVATE cdf_mppi_bench)
endfunction()

# The tools that write meshes/panda/ and the Panda's field bodies (qhull's hulls).
find_package(Qhull REQUIRED)
add_library(cdf_mppi_hull STATIC ConvexHull.cpp)
target_link_libraries(cdf_mppi_hull PUBLIC cdf_mppi Qhull::qhullcpp Qhull::qhull_r)
cdf_mppi_benchmark(convex_meshes)
target_link_libraries(convex_meshes PRIVATE cdf_mppi_hull)
cdf_mppi_benchmark(fit_capsules)
cdf_mppi_benchmark(disable_collisions)
# The UR5-like arm's cylinders (meshes/ur5/).
cdf_mppi_benchmark(ur5_meshes)
target_link_libraries(fit_capsules PRIVATE cdf_mppi_hull)
cdf_mppi_benchmark(bench_two_link)
cdf_mppi_benchmark(cdf_build)
cdf_mppi_benchmark(cdf_accuracy)
cdf_mppi_benchmark(bench_panda)
cdf_mppi_benchmark(plot_two_link)
cdf_mppi_benchmark(plot_scene)
cdf_mppi_benchmark(ompl_bench)
cdf_mppi_benchmark(soak)
cdf_mppi_benchmark(cdf_plan)
cdf_mppi_benchmark(make_problems)
# The planning command and the problem generator are installed with the
# package (the experiments are linked into them statically).
install(TARGETS cdf_plan make_problems RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Google Benchmark programs: timings, never asserted in tests.
find_package(benchmark REQUIRED)
cdf_mppi_benchmark(validator_bench)
target_link_libraries(validator_bench PRIVATE benchmark::benchmark)
cdf_mppi_benchmark(micro_bench)
target_link_libraries(micro_bench PRIVATE benchmark::benchmark)
