#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace cdf_mppi::planning {

/// One problem of a problem set: a robot in a scene, from a start to a goal.
/// Paths are as the file gives them, resolved against its folder.
struct ProblemSpec {
  std::string name;   ///< unique in the set; names the benchmark's experiment and log
  std::string urdf;   ///< the robot
  std::string srdf;   ///< its disable_collisions pairs ("" for none)
  std::string scene;  ///< any file loadSceneFile reads
  Eigen::VectorXd start, goal;
  std::map<std::string, double> heldJoints;  ///< "joints": held at these positions
};

/// A list of planning problems read from YAML, the unit a benchmark runs and
/// a cluster job array slices (shard()).
///
///     robot:                       # every problem's, unless it names its own
///       urdf: ../robots/panda/panda.urdf
///       srdf: ../robots/panda/panda.srdf
///     problems:
///       - name: table_000
///         scene: table_000.yaml    # relative to this file, as every path
///         start: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
///         goal:  [0.4, 0.2, 0, -1.9, 0, 2.1, 0.785]
///         joints: {panda_finger_joint1: 0.04}   # optional
///         urdf: other.urdf                      # optional, with srdf
///
/// Unknown keys, a missing field, a duplicate name, a value that is not a
/// finite number are errors naming the file, the problem and the field. The
/// number of joints is the robot's business: sceneProblem checks it.
class ProblemSet {
 public:
  ProblemSet() = default;
  explicit ProblemSet(std::vector<ProblemSpec> problems);

  /// Reads a problem-set file; one over Scene::kMaxFileBytes is refused
  /// naming its size before it is read (readFileWithin).
  static ProblemSet load(const std::string& path);
  /// Parses problem-set YAML; `source` names it in messages and `folder`
  /// resolves its relative paths.
  static ProblemSet parse(const std::string& yaml, const std::string& source,
                          const std::string& folder);
  /// Writes the set with every path relative to the file's folder where it
  /// can be (absolute otherwise), so that the folder can move.
  void save(const std::string& path) const;

  const std::vector<ProblemSpec>& problems() const { return problems_; }
  std::size_t size() const { return problems_.size(); }

  /// Slice `index` of `count` (0-based), problems index, index + count, ...:
  /// interleaved, so that slices of a set ordered by family get alike work.
  /// Throws Error unless 0 <= index < count.
  ProblemSet shard(std::size_t index, std::size_t count) const;

 private:
  std::vector<ProblemSpec> problems_;
};

/// "i/n" (1-based, as Slurm's array indices and GNU parallel's {#} count)
/// as the 0-based slice index and the count; throws Error naming the text.
std::pair<std::size_t, std::size_t> parseShard(const std::string& text);

}  // namespace cdf_mppi::planning
