world:
  collision_objects:
    - id: tabhle
      pose:
        position: {x: 0.5, y: 0.0, z: 0.2}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      primitives:
        - type: 1
          dimensions: [1.0, 0.6, 0.02]
        - type: 3
          dimensions: [5.4, 0.03]
      primitive_poses:
        - position: {x: 1.0, y: 0.0, z: 0.0}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
        - position: {x: 0.4, y: 0.25, z: -0.2}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
    - id: ballCCCCCCCÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿCCCCCCCC
      primitives:
        - type: 2
          dimensions: [0.05]
      primitive_poses:
        - position: {x: 0.3, y: -0.3, z: 0.5}
          orientation: {x: 0.0, y: 0.0, z: 0.7071068, w: 0.7071068}
      operation: 0
