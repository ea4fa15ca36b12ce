#pragma once

#include <string>

#include "cdf_mppi/scene/Scene.h"

namespace cdf_mppi {

/// Scenes as MoveIt users have them: the YAML of a moveit_msgs/PlanningScene
/// (what `rostopic echo`, `ros2 topic echo` or a saved scene message give).
///
/// Read: `world.collision_objects`, each with its `id`, an optional object
/// `pose` (position, orientation as a quaternion x y z w) and `primitives`
/// with their `primitive_poses` (relative to the object's pose): BOX
/// (type 1, dimensions x y z), SPHERE (2, radius) and CYLINDER (3, height,
/// radius, along its local z), CONE (4, height, radius, tip up; read as the
/// convex mesh of a 32-sided pyramid around it), and `meshes` (shape_msgs/Mesh: `vertices` x y
/// z, `triangles` with `vertex_indices`) with their `mesh_poses`. Poses are
/// in the robot's base frame (the object's `header.frame_id` is not
/// resolved: export the scene in the base frame). A collision object with
/// several shapes becomes one obstacle per shape, `<id>/<index>`, meshes
/// after primitives. An object whose `operation` is REMOVE (1) is skipped.
/// `robot_state.joint_state` gives the scene's joint positions
/// (Scene::jointValues).
///
/// Refused with an Error naming the source, the object and the field: an
/// unknown primitive type,
/// missing or non-positive dimensions, shapes and poses of different counts,
/// a triangle that indexes no vertex, a quaternion whose norm is off 1 by more than 1e-3 (a
/// smaller deviation, the rounding of an exported file, is normalised), and
/// any malformed YAML, a file over Scene::kMaxFileBytes. Unknown keys are ignored, as MoveIt's
/// messages carry many this reader does not need.
Scene parseMoveItScene(const std::string& yaml, const std::string& source);
Scene loadMoveItScene(const std::string& path);

/// MoveIt's `.scene` text, as RViz's "Export" and
/// PlanningScene::saveGeometryToStream write it:
///
///     <scene name>
///     * <object id>
///     px py pz              the object's pose (MoveIt >= 1.1 and MoveIt 2 only)
///     qx qy qz qw
///     <number of shapes>
///     <shape>               per shape: its type and dimensions, as below,
///     px py pz              its pose (relative to the object's; in the robot's
///     qx qy qz qw           base frame in the old format),
///     r g b a               its colour (ignored)
///     <number of subframes> (MoveIt >= 1.1 only; then per subframe its name
///                           and pose, read past)
///     * <next object id> ...
///     .
///
/// Shapes: `box` `x y z`; `sphere` `r`; `cylinder` `r l` and `cone` `r l`
/// (radius, then length along the local z; a cone with its tip up, read as
/// the convex mesh the YAML reader makes of a CONE); `mesh` `<vertices>
/// <triangles>`, then x y z per vertex and three vertex indices per
/// triangle. Tokens are read as MoveIt reads them, across line breaks. The
/// format is decided at the first object, as MoveIt decides it: the old one
/// (MoveIt 1.0, no object pose, no subframes) unless the two lines after
/// its `* id` hold 3 and 4 values (a pose). Obstacles are named as
/// parseMoveItScene names them (`<id>`, or `<id>/<index>` for an object of
/// several shapes). Reading stops at the `.`.
///
/// Refused with an Error naming the source, the line and the object: an
/// unknown shape type (a `plane` too: it is infinite), a missing or
/// non-positive dimension, a value that is not a number, a count that is not
/// a non-negative integer, a triangle that indexes no vertex, a quaternion
/// off unit norm by more than 1e-3 (smaller deviations are normalised), a
/// file that ends before its `.`, one over Scene::kMaxFileBytes.
Scene parseMoveItSceneText(const std::string& text, const std::string& source);
Scene loadMoveItSceneText(const std::string& path);

/// A scene file by its extension: `.json` (Scene::load), `.yaml` / `.yml`
/// (loadMoveItScene), `.scene` (loadMoveItSceneText). Throws Error naming the
/// file otherwise.
Scene loadSceneFile(const std::string& path);

/// The scene as the YAML of a moveit_msgs/PlanningScene, what
/// parseMoveItScene reads back (and MoveIt loads): `name` "cdf_mppi_scene",
/// `robot_state.joint_state` from Scene::jointValues, and one collision
/// object per obstacle (operation 0, ADD) so that ids survive a round trip.
/// An object's `pose` is the obstacle's pose, in the robot's base frame:
/// `header.frame_id` is the placeholder "world", which a user whose planning
/// frame is not the base frame must rename. Spheres, boxes and cylinders
/// are one primitive (SPHERE [radius], BOX [x, y, z], CYLINDER [height,
/// radius]) at the identity `primitive_poses`; a mesh is one shape_msgs/Mesh
/// at the identity `mesh_poses`. A point cloud whose radius is positive is
/// one object of SPHERE primitives of that radius, one per point (read back
/// as the spheres `<id>/<k>`, or `<id>` for a single point); a cloud of bare
/// points (radius 0) has no MoveIt shape and is refused with an Error naming
/// the obstacle. Numbers are written in their shortest form that reads back
/// exactly (std::to_chars), so equal scenes give byte-identical text.
std::string toMoveItYaml(const Scene& scene);
/// Writes toMoveItYaml(scene) to `path`; throws Error naming the file when
/// it cannot be written.
void saveMoveItScene(const Scene& scene, const std::string& path);

}  // namespace cdf_mppi
