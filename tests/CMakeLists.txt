find_package(GTest REQUIRED)
include(GoogleTest)

get_filename_component(CDF_MPPI_REFERENCE_DIR "${PROJECT_SOURCE_DIR}/../shared/reference" ABSOLUTE)

function(cdf_mppi_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cdf_mppi_experiments GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    CDF_MPPI_REFERENCE_DIR="${CDF_MPPI_REFERENCE_DIR}"
    CDF_MPPI_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

cdf_mppi_test(test_robot_model)
cdf_mppi_test(test_collision)
target_link_libraries(test_collision PRIVATE fcl)  # FCL's own distances as the reference
cdf_mppi_test(test_scene)
cdf_mppi_test(test_grid_cdf)
cdf_mppi_test(test_control)
cdf_mppi_test(test_library_cdf)
cdf_mppi_test(test_ompl_plugin)
cdf_mppi_test(test_ompl_citizen)
cdf_mppi_test(test_threads)
cdf_mppi_test(test_moveit_scene)
cdf_mppi_test(test_input_bounds)
cdf_mppi_test(test_problem_families)
cdf_mppi_test(test_problem_set)
cdf_mppi_test(test_second_arm)

# OneStepMppi::step allocates nothing: the library compiled once more for
# this test alone, with Eigen's run-time allocation check compiled in
# (EIGEN_RUNTIME_NO_MALLOC; its assertion needs NDEBUG off) and otherwise as
# cdf_mppi is; the test counts operator new besides. Not in a sanitized
# build: a second sanitized library would double its build for a count the
# plain build already checks.
if(NOT CDF_MPPI_SANITIZER_FLAGS)
  get_target_property(cdf_mppi_sources cdf_mppi SOURCES)
  list(TRANSFORM cdf_mppi_sources PREPEND "${PROJECT_SOURCE_DIR}/")
  add_library(cdf_mppi_no_malloc STATIC EXCLUDE_FROM_ALL ${cdf_mppi_sources})
  target_include_directories(cdf_mppi_no_malloc PUBLIC $<TARGET_PROPERTY:cdf_mppi,INCLUDE_DIRECTORIES>)
  target_compile_definitions(cdf_mppi_no_malloc
    PUBLIC EIGEN_RUNTIME_NO_MALLOC PRIVATE $<TARGET_PROPERTY:cdf_mppi,COMPILE_DEFINITIONS>)
  target_compile_options(cdf_mppi_no_malloc PUBLIC -UNDEBUG)
  target_link_libraries(cdf_mppi_no_malloc PUBLIC $<TARGET_PROPERTY:cdf_mppi,LINK_LIBRARIES>)
  add_executable(test_no_allocation test_no_allocation.cpp)
  target_link_libraries(test_no_allocation PRIVATE cdf_mppi_no_malloc GTest::gtest_main)
  gtest_discover_tests(test_no_allocation DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# The exported package as a user sees it: install into a temporary prefix,
# check that nothing installed names IPOPT (the experiments' dependency),
# then configure, build and run ompl_plugin/example, which links
# cdf_mppi::cdf_mppi_ompl alone, against that prefix (its data too:
# CDF_MPPI_DATA_DIR, so the source tree cannot stand in).
# A sanitized library needs its runtime in the example too, and the same
# Eigen allocator (CMakeLists.txt).
set(example_flags "")
if(CDF_MPPI_SANITIZER_FLAGS)
  set(example_flags "${CDF_MPPI_SANITIZER_FLAGS} -DEIGEN_MALLOC_ALREADY_ALIGNED=1")
endif()
add_test(NAME OmplExampleAgainstInstalledPackage
  COMMAND sh -c "set -e
rm -rf \"$0\"
\"$1\" --install \"$2\" --prefix \"$0/prefix\"
\"$1\" -S \"$3\" -B \"$0/build\" -DCMAKE_PREFIX_PATH=\"$0/prefix\" -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON \"-DCMAKE_CXX_COMPILER=$5\" \"-DCMAKE_CXX_FLAGS=$4\"
if grep -rqi ipopt \"$0/prefix/include\" \"$0/prefix/lib\"; then echo 'the installed package names IPOPT'; exit 1; fi
\"$1\" --build \"$0/build\"
export CDF_MPPI_DATA_DIR=\"$0/prefix/share/cdf_mppi\"
\"$0/build/plan_two_link\"
cd \"$0\" && \"$0/build/benchmark_two_link\" 2 && test -s two_link.log"
    ${CMAKE_CURRENT_BINARY_DIR}/example_against_install ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
    ${PROJECT_SOURCE_DIR}/ompl_plugin/example "${example_flags}" ${CMAKE_CXX_COMPILER})
set_tests_properties(OmplExampleAgainstInstalledPackage PROPERTIES TIMEOUT 600)

# Reproducibility: the same command and seed gives the same JSON report but
# for its timings, across runs and worker thread counts.
if(CDF_MPPI_BUILD_BENCHMARKS)
  foreach(program bench_two_link bench_panda ompl_bench)
    add_test(NAME Reproducible.${program}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_reproducible.sh
              ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/reproducible_${program}
              ${program})
    set_tests_properties(Reproducible.${program} PROPERTIES TIMEOUT 600)
  endforeach()
  add_test(NAME CdfPlan.TwoLinkMoveItScene
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_cdf_plan.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cdf_plan)
  set_tests_properties(CdfPlan.TwoLinkMoveItScene PROPERTIES TIMEOUT 600)
  add_test(NAME OmplBench.ProblemSet
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_problem_set.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/problem_set)
  set_tests_properties(OmplBench.ProblemSet PROPERTIES TIMEOUT 600)
  # A finger's capsule count is the whole of what follows '=': "2x" is
  # refused, not read as 2.
  add_test(NAME FitCapsules.RefusesAFingerCountThatIsNotANumber
    COMMAND fit_capsules --urdf ${PROJECT_SOURCE_DIR}/robots/panda/panda.urdf
            --fingers panda_leftfinger=2x --out ${CMAKE_CURRENT_BINARY_DIR}/fit_refused.yaml)
  set_tests_properties(FitCapsules.RefusesAFingerCountThatIsNotANumber PROPERTIES
    PASS_REGULAR_EXPRESSION "--fingers: 'panda_leftfinger=2x' is not LINK=N")
endif()
