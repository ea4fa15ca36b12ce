world:
  collision_objects:
    - header: {frame_id: panda_link0}
      id: table
      pose:
        position: {x: 0.5, y: 0.0, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.7071068, w: 0.7071068}
      primitives:
        - type: 1
          dimensions: [0.8, 0.4, 0.02]
        - type: 3
          dimensions: [0.4, 0.02]
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.4}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        - position: {x: 0.3, y: 0.0, z: 0.2}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      operation: 0
    - id: can
      primitives: [{type: 2, dimensions: [0.03]}]
      primitive_poses: [{position: {x: 0.4, y: 0.1, z: 0.45}}]
    - id: gone
      operation: 1
