# The default scene: what `snakemake --cores 2` runs. 1000 mobile disks (the paper
# has 10^4) at the paper's contact law, pressure and strain amplitude; the drive is 5x
# faster than the paper's (inertial number 1.8e-3, still quasi-static) and the
# timestep 1.25x the paper's (t_c / 10). Eight mu values from 0 to 1. About 15
# minutes on two cores; the README says what it gives up.
scene: default
sweep:
  mu: [0, 0.001, 0.01, 0.02, 0.05, 0.1, 0.2, 1.0]
  seeds: [1]
  cycles: 120
model:
  n_mobile: 1000
protocol:
  strain_rate: 0.5        # T = 0.4 s
  timestep: 5.0e-5        # 8000 steps a cycle
  compaction_time: 0.6
  settle_time: 0.1
sampling:
  transient_cycles: 40
  window_cycles: 20
  samples_per_cycle: 40
execution:
  chunk_cycles: 40
