$schema: "https://json-schema.org/draft/2020-12/schema"
title: silostudy scene
description: What `silostudy run` simulates. SI units throughout.
type: object
additionalProperties: false
required: [material, time_step, duration, grains]
$defs:
  vec3:
    type: array
    items: {type: number}
    minItems: 3
    maxItems: 3
  positive: {type: number, exclusiveMinimum: 0}
  nonnegative: {type: number, minimum: 0}
properties:
  material:
    type: object
    additionalProperties: false
    required: [youngs_modulus, poisson_ratio, restitution, friction, density]
    properties:
      youngs_modulus: {type: number, exclusiveMinimum: 0, description: "Pa, > 0"}
      poisson_ratio: {type: number, minimum: -0.99, exclusiveMaximum: 0.5, description: "[-0.99, 0.5)"}
      shear_modulus: {type: number, exclusiveMinimum: 0, description: "Pa, > 0 (default Y / (2 (1 + nu)))"}
      restitution: {type: number, exclusiveMinimum: 0, maximum: 1, description: "(0, 1]"}
      friction: {type: number, minimum: 0, description: ">= 0"}
      density: {type: number, exclusiveMinimum: 0, description: "kg/m^3, > 0"}
      conventions:
        type: object
        additionalProperties: false
        description: "model conventions where DEM codes differ (silostudy.material.Conventions)"
        properties:
          normal_force: {enum: [clipped, attractive]}
          spring_rotation: {enum: [rescale, project]}
          damping: {enum: [calibrated, textbook]}
          wall_lever: {enum: [surface, radius]}
  gravity: {$ref: "#/$defs/vec3", description: "m/s^2, default [0, 0, -9.81]"}
  time_step: {type: number, exclusiveMinimum: 0, description: "s, > 0 and below the stability limit"}
  duration: {type: number, minimum: 0, description: "s, >= 0"}
  neighbour_skin: {type: number, exclusiveMinimum: 0, description: "m, > 0 (default: a tenth of the largest grain diameter)"}
  impact_speed: {type: number, exclusiveMinimum: 0, description: "m/s, the speed for the collision-time check (default: from gravity and the scene's size)"}
  orientations: {type: boolean, description: "integrate orientation quaternions (default false)"}
  grains:
    type: object
    additionalProperties: false
    required: [radius]
    properties:
      radius: {type: number, exclusiveMinimum: 0, description: "m, > 0"}
      positions: {type: array, items: {$ref: "#/$defs/vec3"}, minItems: 1}
      velocities: {type: array, items: {$ref: "#/$defs/vec3"}}
      angular_velocities: {type: array, items: {$ref: "#/$defs/vec3"}}
      packing:
        type: object
        additionalProperties: false
        required: [count, box]
        properties:
          count: {type: integer, minimum: 1, description: ">= 1"}
          seed: {type: integer, minimum: 0}
          box:
            type: array
            items: {$ref: "#/$defs/vec3"}
            minItems: 2
            maxItems: 2
            description: "[[xmin, ymin, zmin], [xmax, ymax, zmax]] in m"
          max_speed: {type: number, minimum: 0, description: "m/s, >= 0; random initial speeds up to it"}
    oneOf:
      - required: [positions]
      - required: [packing]
  walls:
    type: array
    description: "walls of the kinds in silostudy.dem.wallkinds (the items' schema comes from that table)"
  outputs:
    type: object
    additionalProperties: false
    properties:
      snapshot_interval: {type: number, exclusiveMinimum: 0, description: "s, > 0"}
      fields:
        type: array
        items: {enum: [position, velocity, angular_velocity, orientation]}
      energy_interval: {type: number, exclusiveMinimum: 0, description: "s, > 0"}
