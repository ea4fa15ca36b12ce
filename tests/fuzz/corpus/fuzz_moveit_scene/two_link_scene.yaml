# The paper's two circles as a MoveIt PlanningScene (moveit_msgs YAML), as
# `ros2 topic echo /monitored_planning_scene` would print it: spheres are
# SolidPrimitive type 2, dimensions [radius].
name: two_link_paper
world:
  collision_objects:
    - header: {frame_id: base}
      id: circle_1
      pose:
        position: {x: 2.3, y: -2.3, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      primitives:
        - type: 2
          dimensions: [0.3]
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.0}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      operation: 0
    - header: {frame_id: base}
      id: circle_2
      primitives:
        - type: 2
          dimensions: [0.3]
      primitive_poses:
        - position: {x: 0.0, y: 2.45, z: 0.0}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      operation: 0
