#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace cdf_mppi {

/// The points of a cloud file as a depth camera's driver writes them:
/// PCD (DATA ascii or binary; binary_compressed is refused) and PLY (format
/// ascii or binary_little_endian), by extension. Only x, y and z are read,
/// as float or double; points with a non-finite coordinate (a depth
/// camera's "no return") are dropped. Throws Error naming the file and what
/// is wrong: an unknown format, a missing field, a truncated body (fewer
/// bytes or values than the header promises), a file over `maxBytes`.
std::vector<Eigen::Vector3d> loadPointCloud(const std::string& path,
                                            std::uintmax_t maxBytes = std::uintmax_t{64} << 20);

/// One point per occupied cube of side `voxel` (the mean of those in it), in
/// the order the cubes are first met. Throws Error unless `voxel` > 0.
std::vector<Eigen::Vector3d> voxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel);

}  // namespace cdf_mppi
