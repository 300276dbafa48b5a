$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  A scene (the model's numbers, the protocol, the sampling) and a sweep over
  friction coefficients, seeds and cycle counts. Units are cgs. Defaults are the
  paper's parameters wherever the paper gives one.
type: object
additionalProperties: false
required: [scene, sweep]
properties:
  scene:
    type: string
    pattern: "^[A-Za-z0-9_.-]+$"
    description: name of the scene; results go to results/{scene}/
  engine:
    enum: [lammps, liggghts]
    default: lammps
    description: which engine runs the scene
  sweep:
    description: >
      Either a grid (mu x seeds, every run `cycles` long) or an explicit table
      `runs: {mu: [cycles of each independent run, ...]}` whose runs get seeds
      first_seed, first_seed + 1, ... in table order.
    type: object
    additionalProperties: false
    properties:
      mu:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/mu"}
      seeds:
        type: array
        minItems: 1
        items: {type: integer, minimum: 1, maximum: 2147483647, description: "at most 2^31 - 1: what every file holds exactly (netCDF-3's int32 attributes)"}
        default: [1]
      cycles:
        type: integer
        minimum: 1
      runs:
        type: object
        minProperties: 1
        propertyNames: {$ref: "#/$defs/mu_text"}
        additionalProperties:
          type: array
          minItems: 1
          items: {type: integer, minimum: 1}
      first_seed: {type: integer, minimum: 1, maximum: 2147483647, default: 1, description: "the first run's seed of a runs table (seeds at most 2^31 - 1)"}
    oneOf:
      - required: [mu, cycles]
        not: {required: [runs]}
      - required: [runs]
        not: {anyOf: [{required: [mu]}, {required: [cycles]}, {required: [seeds]}]}
  model:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_mobile: {type: integer, minimum: 20, maximum: 10000000, default: 10000, description: "mobile disks, at least 20 (fewer leave the top wall a rigid body of one or two disks and the pack no bulk) and at most 10^7 (the planner lays out the cell to count its atoms)"}
      d_small: {type: number, exclusiveMinimum: 0, default: 1.0, description: "cm"}
      d_big: {type: number, exclusiveMinimum: 0, default: 1.4, description: "cm"}
      small_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.6666666666666666}
      density: {type: number, exclusiveMinimum: 0, default: 1.0, description: "areal, g cm^-2"}
      kn: {type: number, exclusiveMinimum: 0, default: 2.0e+8, description: "g cm^-1 s^-2; kt = 2/7 kn"}
      gamma_n: {type: number, minimum: 0, default: 11900, description: "cm^-1 s^-1; gamma_t = gamma_n / 2"}
  protocol:
    type: object
    additionalProperties: false
    default: {}
    properties:
      pressure: {type: number, exclusiveMinimum: 0, default: 98100, description: "g s^-2 (force per length)"}
      strain_amplitude: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.05}
      strain_rate: {type: number, exclusiveMinimum: 0, default: 0.1, description: "the drive's strain rate, s^-1: its mean |d gamma / dt| (T = 4 gamma0 / rate), or its peak with rate_is peak"}
      rate_is: {type: string, enum: [mean, peak], default: mean, description: "how strain_rate is read: mean (the paper's 0.1 s^-1 gives T = 2 s) or peak (T = 2 pi gamma0 / rate = pi s); docs/model-choices.md"}
      timestep: {type: number, exclusiveMinimum: 0, default: 4.0e-5, description: "s"}
      compaction_time: {type: number, exclusiveMinimum: 0, default: 1.0, description: "s of frictionless compaction"}
      settle_time: {type: number, exclusiveMinimum: 0, default: 0.2, description: "s at the run's mu before the shear"}
      compaction_mu: {type: number, minimum: 0, default: 0.0}
      spin: {type: number, minimum: 0, description: "rms angular velocity (rad/s, Gaussian, seed-determined) the disks are created with; the frictionless compaction keeps it, friction damps it once the run starts. Unset: half the strain rate, the rotation rate of the mean shear flow (so that at mu = 0, where no torque acts, the disks rotate slowly and ballistically, as the paper reports); 0: at rest, and the RMSD at mu = 0 is identically 0"}
      allow_unstable_timestep: {type: boolean, default: false, description: "run even if the timestep guard refuses (for stability studies)"}
  sampling:
    type: object
    additionalProperties: false
    default: {}
    properties:
      transient_cycles: {type: integer, minimum: 1, default: 1000, description: "cycles discarded as aging before the kept frames"}
      window_cycles: {type: integer, minimum: 1, default: 700, description: "cycles of the measurement window (contact samples, quarter-cycle frames)"}
      window_at:
        description: "where the measurement window lies in the kept cycles: end (the last window_cycles of sweep.cycles, in the steady part; a self-extending run's window stays there), start (right after the transient) or the window's first cycle"
        default: end
        oneOf:
          - {type: string, enum: [start, end]}
          - {type: integer, minimum: 0}
      samples_per_cycle: {type: integer, minimum: 4, multipleOf: 4, default: 100, description: "a multiple of 4, so that maximal strain is a sample"}
      keep_contact_samples: {type: boolean, default: true}
      keep_dumps: {type: boolean, default: false, description: "keep the raw contact-sample dumps after conversion"}
      cycle_forces: {type: string, enum: [all, window], default: all, description: "the frames of cycle_contacts.nc that keep fn and ft: all, or the measurement window's (NaN after it; only the maps read them, at the window's first frame)"}
      traj_format: {type: string, enum: [amber, compressed], default: amber, description: "traj.nc and traj_quarter.nc: amber (the AMBER convention's netCDF-3, which every trajectory reader opens) or compressed (netCDF-4, byte shuffle and zlib, lossless; the same variables)"}
      traj_bits: {type: integer, minimum: 1, maximum: 52, description: "with traj_format compressed: keep this many mantissa bits of the coordinates (netCDF BitRound; lossy, docs/cost.md). Unset: every bit"}
      traj_period: {type: integer, minimum: 1, default: 1, description: "a power of 2, with traj_format compressed: traj.nc keeps the frames of the multiples of this many cycles, the window's and the last, and beside them every cycle's series and the sums of the pairs of frames the analysis would otherwise need (lossless; analysis.overlap_a is then fixed at the store; docs/long-runs.md). 1: every frame"}
      keep_cycle_dumps: {type: boolean, default: true, description: "keep each chunk's per-cycle dumps (frames gzipped, contact records) after traj.nc and cycle_contacts.nc hold them; false keeps one copy, the stores, which a run extended later appends to (a store format that changes then needs the engine run again)"}
  execution:
    type: object
    additionalProperties: false
    default: {}
    properties:
      chunk_cycles: {type: integer, minimum: 1, default: 100, description: "cycles per restartable chunk: the most a killed engine job loses"}
      ranks: {type: integer, minimum: 1, default: 1, description: "MPI ranks per engine job"}
      max_hours: {type: number, exclusiveMinimum: 0, default: 8, description: "the most wall time a run of the workflow may be estimated to take on its cores for what is left of the scene (workflow/lib/shear_workflow/cost.py); a larger scene is refused until this is raised"}
      time_limit_minutes: {type: integer, minimum: 10, default: 1440, description: "the scheduler's wall-time limit per job: an engine job runs as many chunks as fit it; a chunk asking for more stops the workflow before it runs"}
  extension:
    description: >
      Runs that extend themselves: with max_cycles set, a run goes on past its
      `cycles`, a chunk at a time, until the criteria in `until` hold or it reaches
      max_cycles. `cycles` is then the shortest a run may be.
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_cycles: {type: integer, minimum: 0, default: 0, description: "the longest a run may grow (0: every run is exactly its cycles long)"}
      until:
        type: array
        uniqueItems: true
        items: {enum: [steady, tau_tmsd, tau_cont, tau_vor, tau_qs]}
        default: [steady, tau_tmsd, tau_cont]
        description: "steady: the aging test passes; tau_*: that relaxation time is measured, not censored"
  analysis:
    type: object
    additionalProperties: false
    default: {}
    properties:
      overlap_a: {type: number, exclusiveMinimum: 0, default: 0.3, description: "self-overlap threshold, in d_s"}
      d2min_cutoff: {type: number, exclusiveMinimum: 0, default: 2.0, description: "D2min neighbour cutoff, in d_s"}
      eps: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 1.0e-6, description: "Coulomb-edge tolerance"}
      lag_grid: {type: string, enum: [auto, all, banded], default: auto, description: "dynamics lags: all (every lag and origin, the run in memory), banded (one pass over the frames, bounded memory: every lag below 32 cycles, then 16 an octave over fewer origins), auto (all when it fits memory_gb)"}
      memory_gb: {type: number, exclusiveMinimum: 0, default: 4, description: "memory the dynamics analysis may use (GB): above it, lag_grid auto takes the banded grid"}
      slope_decades: {type: number, exclusiveMinimum: 0, default: 1, description: "the long-time MSD slopes are fitted over the last this many decades of each run's lags, [t_max / 10^k, t_max] (the paper: its last three of 6e4 cycles)"}
      cage_size: {type: number, exclusiveMinimum: 0, default: 0.1, description: "in d_s: a caged run's late TMSD stays below its square (the glass zone's second test)"}
      age_block: {type: integer, minimum: 1, default: 10, description: "cycles a block of the aging series averages over (dynamics.nc age_*, the aging figure)"}
  speed_vs_error:
    description: >
      The speed-against-error study (target `speed_vs_error`): a reference scene and
      variants of it that each move one knob, all at the reference's mu and seeds.
    type: object
    additionalProperties: false
    required: [reference, knobs]
    properties:
      name: {type: string, pattern: "^[A-Za-z0-9_.-]+$", default: speed-vs-error, description: "results go to results/{name}/"}
      reference:
        description: this config's keys that the reference changes (sweep.mu and sweep.seeds required)
        type: object
        additionalProperties: false
        required: [sweep]
        properties:
          sweep:
            type: object
            additionalProperties: false
            required: [mu, seeds]
            properties:
              mu: {type: array, minItems: 1, items: {$ref: "#/$defs/mu"}}
              seeds: {type: array, minItems: 2, items: {type: integer, minimum: 1}, description: "at least two: the seed-to-seed spread is the noise"}
          model: {type: object}
          protocol: {type: object}
          sampling: {type: object}
          execution: {type: object}
          analysis: {type: object}
      knobs:
        description: values to try, one knob at a time
        type: object
        additionalProperties: false
        properties:
          timestep: {type: array, items: {type: number, exclusiveMinimum: 0}}
          strain_rate: {type: array, items: {type: number, exclusiveMinimum: 0}}
          n_mobile: {type: array, items: {type: integer, minimum: 20, maximum: 10000000}}
          samples_per_cycle: {type: array, items: {type: integer, minimum: 4, multipleOf: 4}}
          window_cycles: {type: array, items: {type: integer, minimum: 1}}
      scenes:
        description: config files (relative to the workflow) whose knob combination gets a row knob = scene
        type: array
        items: {type: string}
        default: []
$defs:
  mu_text:
    type: string
    pattern: "^(0|[1-9][0-9]*)?(\\.[0-9]+)?([eE][-+]?[0-9]+)?$"
    minLength: 1
  mu:
    description: friction coefficient (>= 0); a quoted string keeps its spelling in paths
    anyOf:
      - {type: number, minimum: 0}
      - {$ref: "#/$defs/mu_text"}
