find_package(GTest REQUIRED)
include(GoogleTest)

get_filename_component(CDF_MPPI_REFERENCE_DIR "${PROJECT_SOURCE_DIR}/../shared/reference" ABSOLUTE)

function(cdf_mppi_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cdf_mppi::cdf_mppi GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    CDF_MPPI_REFERENCE_DIR="${CDF_MPPI_REFERENCE_DIR}"
    CDF_MPPI_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

cdf_mppi_test(test_robot_model)
cdf_mppi_test(test_collision)
cdf_mppi_test(test_scene)
cdf_mppi_test(test_grid_cdf)
cdf_mppi_test(test_control)
cdf_mppi_test(test_library_cdf)
cdf_mppi_test(test_ompl_plugin)
