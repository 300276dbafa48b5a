# The smallest real scene, used by the tests: three mu values (0, a small one and
# one >= 1), 200 disks, a fast but still quasi-static drive (I = 3.6e-3). The whole
# workflow on it takes about a minute on two cores.
scene: tiny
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
# The study's two-point version (CI): the tiny scene as reference over two seeds,
# and one variant with twice the contact samples (outputs only: the trajectory, so
# phi and TMSD, must not move at all).
speed_vs_error:
  name: speed-vs-error-tiny
  reference:
    sweep: {mu: [0.1], seeds: [1, 2]}
  knobs:
    samples_per_cycle: [40]
  scenes: [configs/tiny.yaml]
