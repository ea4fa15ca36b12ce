# The fuzz build (CDF_MPPI_FUZZ): the libraries instrumented for libFuzzer's
# coverage and checked by AddressSanitizer and UBSan, and one libFuzzer
# target per reader of outside data (tests/fuzz/). .ci/fuzz-smoke configures
# it in build-fuzz with clang, builds it and runs every target.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CDF_MPPI_FUZZ needs clang for libFuzzer "
                      "(-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()
if(CDF_MPPI_SANITIZE)
  message(FATAL_ERROR "CDF_MPPI_FUZZ brings its own sanitizers: leave CDF_MPPI_SANITIZE off")
endif()

# Undefined behaviour stops a run as a crash does, so that it is a finding.
set(CDF_MPPI_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined)
foreach(library cdf_mppi cdf_mppi_ompl cdf_mppi_experiments)
  target_compile_options(${library} PRIVATE
    -fsanitize=fuzzer-no-link ${CDF_MPPI_FUZZ_SANITIZERS} -fno-omit-frame-pointer)
endforeach()
# Whatever links the library needs the sanitizers' runtime.
target_link_options(cdf_mppi PUBLIC ${CDF_MPPI_FUZZ_SANITIZERS})
# EIGEN_MALLOC_ALREADY_ALIGNED as in the sanitized build (CMakeLists.txt),
# public since every user of Eigen must allocate as the library does.
# FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION is libFuzzer's convention for what
# a fuzzer cannot pass (a checksum: src/cdf/ContactLibrary.cpp).
target_compile_definitions(cdf_mppi
  PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1
  PRIVATE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)

add_subdirectory(tests/fuzz)
