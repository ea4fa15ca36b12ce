function(cdf_mppi_program name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cdf_mppi::cdf_mppi Boost::program_options nlohmann_json::nlohmann_json)
endfunction()

cdf_mppi_program(fit_capsules)
