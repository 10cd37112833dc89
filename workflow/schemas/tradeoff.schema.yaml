$schema: "https://json-schema.org/draft/2020-12/schema"
title: silostudy trade-study config (config/tradeoff.yaml)
type: object
additionalProperties: false
required: [study, base, cases, levers]
properties:
  study: {type: string, pattern: "^[A-Za-z0-9_-]+$"}
  base: {type: object, description: "a complete study config (validated by the study schema)"}
  cases:
    type: array
    minItems: 1
    items: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2}
    description: "[D (m), f (Hz)] pairs"
  levers:
    type: object
    additionalProperties: false
    properties:
      youngs_modulus: {$ref: "#/$defs/ladder"}
      dt_fraction: {$ref: "#/$defs/ladder"}
      size: {$ref: "#/$defs/ladder"}
      cg_width: {$ref: "#/$defs/ladder"}
$defs:
  ladder:
    type: object
    additionalProperties: false
    required: [rungs, reference]
    properties:
      rungs: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2}
      reference: {type: number, exclusiveMinimum: 0}
