# The relaxation scene: the paper's headline on one 2-core machine. Relaxation times
# finite on both sides of the glass zone, censored inside it, two seeds per mu.
# The default scene's size, drive and sampling (N = 1000, I = 1.8e-3, dt = t_c / 6.4,
# 100 contact samples a cycle over the last 100 cycles), run 560 cycles so that 500
# are kept after a 60-cycle transient.
#
# Which mu, and why (measured on N = 1000 pilots, one seed, 140 kept cycles):
# - below the zone, 0 to 0.01: tau_cont 37 (0), 31 (1e-3), 132 (3e-3), 110 (0.01)
#   cycles, so 500 kept cycles hold the longest about 4 times;
# - inside the zone, 0.03 and 0.1: every tau censored (the answer there);
# - above it, 0.5 to 10: tau_cont 44 (0.5), 21 (1), 15 (2), 13 (5), 12 (10). Closer to
#   the zone's upper edge (mu_max = 0.2 in the paper) the power law makes tau longer
#   than a run this machine can afford, so the upper branch starts at 0.5.
# Cost: 1 h 37 min on two cores from scratch, 7.5 GB (docs/measurements.yaml).
scene: relaxation
sweep:
  mu: [0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0]
  seeds: [1, 2]
  cycles: 560
model:
  n_mobile: 1000
protocol:
  wall_drive: move        # the drive its committed results (docs/relaxation/) were made with
  strain_rate: 0.5        # T = 0.4 s
  timestep: 8.0e-5        # 5000 steps a cycle
  compaction_time: 0.6
  settle_time: 0.1
sampling:
  transient_cycles: 60
  window_cycles: 100      # the last 100 cycles (window_at end): eta and C-bar of the
  samples_per_cycle: 100  # aged pack, five times the default scene's average
execution:
  chunk_cycles: 100
