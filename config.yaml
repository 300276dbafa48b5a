# The default scene: what `snakemake --cores 2` runs. 1000 mobile disks (the paper
# has 10^4) at the paper's contact law, pressure, strain amplitude and 100 contact
# samples a cycle; the drive is 5x faster than the paper's (inertial number 1.8e-3,
# still quasi-static) and the timestep 2x the paper's (t_c / 6.4). Chosen from the
# speed-against-error study below (docs/speed-vs-error.md): those two knobs
# buy 4.4x and 1.9x for a C-bar shift of +0.4% and nothing beyond the noise, while
# fewer contact samples would buy nothing and bias eta_lock by +58% (40 a cycle).
# Eight mu values from 0 to 1, 180 cycles. About 12 minutes on two cores (docs/cost.md).
scene: default
sweep:
  mu: [0, 0.001, 0.01, 0.02, 0.05, 0.1, 0.2, 1.0]
  seeds: [1]
  cycles: 180
model:
  n_mobile: 1000
protocol:
  strain_rate: 0.5        # T = 0.4 s
  timestep: 8.0e-5        # 5000 steps a cycle
  compaction_time: 0.6
  settle_time: 0.1
sampling:
  transient_cycles: 40
  window_cycles: 20
  samples_per_cycle: 100
execution:
  chunk_cycles: 40

# The speed-against-error study (`snakemake --cores 2 speed_vs_error`, about an hour
# on two cores): a reference at the paper's drive, timestep and sampling (I = 3.6e-4,
# dt = 4e-5 s, 100 samples a cycle) at an affordable N over four seeds, and one knob
# at a time moved from it. Rows knob = scene put the shipped scenes against it.
speed_vs_error:
  reference:
    sweep: {mu: [0.1], seeds: [1, 2, 3, 4]}
    model: {n_mobile: 300}
    protocol: {strain_rate: 0.1, timestep: 4.0e-5, compaction_time: 0.6, settle_time: 0.1}
    sampling: {transient_cycles: 10, window_cycles: 10, samples_per_cycle: 100}
    execution: {chunk_cycles: 40}   # pinned: the default scene's own may change freely
  knobs:
    timestep: [8.0e-5, 1.0e-4, 1.25e-4]     # up to the guard, t_c / 4 = 1.27e-4 s
    strain_rate: [0.5, 1.0, 2.5]            # I = 1.8e-3, 3.6e-3, 9.0e-3
    n_mobile: [150, 600]
    samples_per_cycle: [20, 40]
    window_cycles: [5, 20]
  scenes: [config.yaml, configs/tiny.yaml]
