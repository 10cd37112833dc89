# The speed-accuracy trade study: `snakemake -j2 tradeoff --configfile config/tradeoff.yaml`.
# One lever at a time is moved from the reference rung (marked `reference`); every rung is a full
# fill + discharge (+ coarse-graining) of the cases below. Errors are against the reference rung.
# The reference is the most expensive rung that fits the 2-core machine in ~1 h, not the paper.
study: tradeoff
base:                        # a complete study config (the same schema as config/config.yaml)
  study: tradeoff
  material: {youngs_modulus: 1.0e+7, poisson_ratio: 0.3, restitution: 0.9, friction: 0.5, density: 2655.0}
  grains: {diameter: 5.8e-3, count: 1500}
  silo: {radius: 0.035, height: 0.2}        # Rc/d = 6
  time_step: 2.0e-5
  fill: {seeds: [1], min_time: 0.2, max_time: 3.0}
  discharge:
    duration: 1.2
    stop_fraction: 0.7
    clog_time: 0.5
    snapshots: {interval: 0.05, start: 0.2, contacts: false}
  flowrate: {skip: 0.2, max_fraction: 0.6}
  coarse_graining: {nr: 24, nz: 41}
cases:                       # [D (m), f (Hz)]: a small orifice and a large one
  - [0.017, 0.3]
  - [0.030, 0.3]
levers:
  # Y in Pa with dt scaled to keep the base dt / t_collision (0.039); from the paper's stiffness
  # down by factors of 10. Y = 1e6 trips the 5% overlap guard already in the fill (5.6% of d at
  # t = 0.065 s), and 3e6 is at that edge, so the ladder ends at the default study's 1e7.
  # 5.46e9 Pa with nu = 0.3 is the paper's equivalent modulus Y* = Y / (2 (1 - nu^2)) = 3 GPa.
  youngs_modulus: {rungs: [5.46e+9, 5.46e+8, 5.46e+7, 1.0e+7], reference: 5.46e+9}
  # dt / t_collision at the base Y
  dt_fraction: {rungs: [0.01, 0.02, 0.04, 0.1, 0.2, 0.3], reference: 0.01}
  # Rc / d with N scaled to keep the bed's aspect ratio
  size: {rungs: [3.0, 6.0, 9.0, 16.4], reference: 16.4}      # 16.4: the paper's Rc / d (N ~ 30600)
  # coarse-graining width in grain radii (fields only; same simulation)
  cg_width: {rungs: [0.5, 1.0, 2.0], reference: 0.5}
