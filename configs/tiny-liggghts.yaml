# The tiny scene (configs/tiny.yaml) on LIGGGHTS: the same 200 disks, drive, sampling
# and sweep, for the cross-validation of the two engines (docs/engines.md).
scene: tiny-liggghts
engine: liggghts
sweep:
  mu: [0, 0.1, 1.0]
  seeds: [1]
  cycles: 10
model:
  n_mobile: 200
protocol:
  strain_rate: 1.0        # T = 0.2 s
  timestep: 5.0e-5        # t_c / 10 at the paper's pressure: 4000 steps a cycle
  compaction_time: 0.4
  settle_time: 0.05
sampling:
  transient_cycles: 2
  window_cycles: 3
  samples_per_cycle: 20
execution:
  chunk_cycles: 5
