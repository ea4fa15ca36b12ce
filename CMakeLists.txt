cmake_minimum_required(VERSION 3.16)
project(cdf_mppi VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CDF_MPPI_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CDF_MPPI_BUILD_BENCHMARKS "Build the benchmark programs" ON)
set(CDF_MPPI_SANITIZE OFF CACHE STRING
  "Sanitizers: OFF, address (AddressSanitizer and UBSan; ON means the same) or thread (ThreadSanitizer)")
set_property(CACHE CDF_MPPI_SANITIZE PROPERTY STRINGS OFF address thread)
add_compile_options(-Wall -Wextra)
if(CDF_MPPI_SANITIZE STREQUAL "address" OR CDF_MPPI_SANITIZE STREQUAL "ON")
  set(CDF_MPPI_SANITIZER_FLAGS -fsanitize=address,undefined)
elseif(CDF_MPPI_SANITIZE STREQUAL "thread")
  set(CDF_MPPI_SANITIZER_FLAGS -fsanitize=thread)
elseif(NOT CDF_MPPI_SANITIZE STREQUAL "OFF")
  message(FATAL_ERROR "CDF_MPPI_SANITIZE='${CDF_MPPI_SANITIZE}': use OFF, address or thread")
endif()
if(CDF_MPPI_SANITIZER_FLAGS)
  add_compile_options(${CDF_MPPI_SANITIZER_FLAGS} -fno-omit-frame-pointer)
  add_link_options(${CDF_MPPI_SANITIZER_FLAGS})
  # Under a sanitizer, Eigen would switch to its own aligned allocator while the
  # uninstrumented libompl frees Eigen matrices we allocate with plain free();
  # glibc's malloc is aligned enough on 64-bit targets either way.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(assimp REQUIRED)
find_package(ompl REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

option(BUILD_SHARED_LIBS "Build the library as a shared object" ON)
set(CMAKE_INSTALL_RPATH "${CMAKE_INSTALL_PREFIX}/lib;${CMAKE_INSTALL_PREFIX}/lib/x86_64-linux-gnu")

# Three targets, split where the dependencies split (as OMPL builds its
# optional parts): the library (robot, collision, scene, fields, the control
# law), its OMPL plugin, and the paper's experiments (baselines, the IPOPT QP,
# scenario generators, the problem factory), which only the benchmarks and
# tests use and which is not installed.
add_library(cdf_mppi
  src/DataPath.cpp
  src/robot/Shape.cpp
  src/robot/MeshLoader.cpp
  src/robot/UrdfReader.cpp
  src/robot/RobotModel.cpp
  src/robot/KinematicChain.cpp
  src/collision/CollisionChecker.cpp
  src/collision/CheckerPerThread.cpp
  src/scene/Scene.cpp
  src/scene/MoveItScene.cpp
  src/scene/PointCloudFile.cpp
  src/cdf/DistanceField.cpp
  src/cdf/WorkspacesPerThread.cpp
  src/cdf/CapsuleModel.cpp
  src/cdf/ContactSet.cpp
  src/cdf/GridCdf.cpp
  src/cdf/ContactLibrary.cpp
  src/cdf/ContactLibraryCdf.cpp
  src/control/Controller.cpp
  src/control/NormalSampler.cpp
  src/control/GaussianPolicy.cpp
  src/control/AngleCost.cpp
  src/control/ProgressWindow.cpp
  src/control/PolyhedronProjection.cpp
  src/control/ControlBarrier.cpp
  src/control/OneStepMppi.cpp
  src/control/Episode.cpp
)
add_library(cdf_mppi::cdf_mppi ALIAS cdf_mppi)
target_include_directories(cdf_mppi
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>
  PRIVATE
    ${urdfdom_INCLUDE_DIRS}
)
target_link_libraries(cdf_mppi
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE fcl ${urdfdom_LIBRARIES} ${console_bridge_LIBRARIES} assimp::assimp
          nlohmann_json::nlohmann_json yaml-cpp
)
include(GNUInstallDirs)
target_compile_definitions(cdf_mppi PRIVATE
  CDF_MPPI_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  CDF_MPPI_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/cdf_mppi")

add_library(cdf_mppi_ompl
  ompl_plugin/src/JointStateMap.cpp
  ompl_plugin/src/CdfStateValidityChecker.cpp
  ompl_plugin/src/CdfMotionValidator.cpp
  ompl_plugin/src/CdfMppiPlanner.cpp
  ompl_plugin/src/GuidedMppi.cpp
  ompl_plugin/src/PlannerRegistry.cpp
)
add_library(cdf_mppi::cdf_mppi_ompl ALIAS cdf_mppi_ompl)
target_include_directories(cdf_mppi_ompl
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/ompl_plugin/include>
    $<INSTALL_INTERFACE:include>
    ${OMPL_INCLUDE_DIRS}
)
target_link_libraries(cdf_mppi_ompl PUBLIC cdf_mppi ${OMPL_LIBRARIES})

add_library(cdf_mppi_experiments STATIC
  src/experiments/Scenarios.cpp
  src/experiments/RandomSampling.cpp
  src/experiments/HorizonMppi.cpp
  src/experiments/CdfQp.cpp
  src/experiments/ProblemFactory.cpp
  src/experiments/ProblemSet.cpp
  src/experiments/ProblemFamilies.cpp
  src/experiments/ValidatorComparison.cpp
)
target_link_libraries(cdf_mppi_experiments PUBLIC cdf_mppi_ompl PRIVATE PkgConfig::IPOPT yaml-cpp)

# libFuzzer targets for the readers of outside data (clang; cmake/Fuzz.cmake).
option(CDF_MPPI_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(CDF_MPPI_FUZZ)
  include(cmake/Fuzz.cmake)
endif()

if(CDF_MPPI_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(CDF_MPPI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Installation as a CMake package: find_package(cdf_mppi) gives cdf_mppi::cdf_mppi
# and cdf_mppi::cdf_mppi_ompl.
include(CMakePackageConfigHelpers)
install(TARGETS cdf_mppi cdf_mppi_ompl EXPORT cdf_mppiTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/cdf_mppi ompl_plugin/include/cdf_mppi
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN experiments EXCLUDE)
install(DIRECTORY robots DESTINATION ${CMAKE_INSTALL_DATADIR}/cdf_mppi)
# meshes/ holds what the project generates; a fresh checkout has none (git
# keeps no empty folder), which must not fail the installation.
install(DIRECTORY meshes DESTINATION ${CMAKE_INSTALL_DATADIR}/cdf_mppi OPTIONAL)
install(EXPORT cdf_mppiTargets NAMESPACE cdf_mppi::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cdf_mppi)
configure_package_config_file(cmake/cdf_mppiConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cdf_mppiConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cdf_mppi)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cdf_mppiConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cdf_mppiConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cdf_mppiConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cdf_mppi)
