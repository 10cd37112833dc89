$schema: "https://json-schema.org/draft/2020-12/schema"
title: silostudy trade-study config (config/tradeoff.yaml)
type: object
additionalProperties: false
required: [study, base, cases, levers, replicates]
properties:
  study: {type: string, pattern: "^[A-Za-z0-9_-]+$"}
  base: {type: object, description: "a complete study config (validated by the study schema)"}
  cases:
    type: array
    minItems: 1
    items: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2}
    description: "[D (m), f (Hz)] pairs"
  replicates:
    type: object
    additionalProperties: false
    required: [pilot, max, budget_core_hours]
    properties:
      pilot: {type: integer, minimum: 2, description: ">= 2 fills of every rung first"}
      max: {type: integer, minimum: 2, description: ">= pilot, at most base.fill.seeds"}
      budget_core_hours: {type: number, exclusiveMinimum: 0, description: "> 0, pilot included"}
  targets:
    type: object
    description: "{quantity: {case label: half-width}}: the 95% half-width each paired error must reach"
    additionalProperties: false
    properties:
      Q: {$ref: "#/$defs/per_case"}
      kinetic_pressure: {$ref: "#/$defs/per_case"}
  levers:
    type: object
    description: "lever name -> ladder; the name is its kind unless `kind` says otherwise"
    additionalProperties: {$ref: "#/$defs/ladder"}
$defs:
  per_case:
    type: object
    additionalProperties: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
  ladder:
    type: object
    additionalProperties: false
    required: [rungs, reference]
    properties:
      kind: {enum: [youngs_modulus, dt_fraction, size, duration, flow_skip, combined, cg_width]}
      rungs: {type: array, items: {type: number, minimum: 0}, minItems: 2}
      reference: {type: number, minimum: 0}
      restitution: {type: number, exclusiveMinimum: 0, maximum: 1, description: "dt_fraction ladders: the material's e"}
      youngs_modulus: {type: number, exclusiveMinimum: 0, description: "size ladders: the material's Y (Pa), dt scaled to keep the base's dt / t_collision"}
      settings: {type: array, items: {type: object}, description: "combined: rung k sets these levers at once"}
