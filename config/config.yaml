# The default experiment: a generated humanoid family (no download needed).
# Every key is documented in config/schema.yaml.
results: results
database:
  name: humanoid
  generate:
    kind: humanoid
    shapes: 24
    seed: 0
segment:
  parts: 10
align:
  reference: null
interpolate:
  pairs:
    - [pose_001, pose_007]
  random_pairs: 2
  pairs_seed: 0
  frames: 7
  methods: [parts, paper, whole, linear, arap]
  prune_factor: 1.5
  seam_width: 2
  taubin_passes: 20
  avoid: []
  avoid_self_intersecting: null
  stretch: auto
  progress: length
  contact_routes: 0
evaluate:
  parts: []
  pairs: 3
  seed: 0
export:
  format: ply
augment:
  # 20 pairs (the schema's default is 0, off) for the target `augmentation`.
  # The evaluation never uses an augmentation pair, so augment.pairs and
  # augment.seed can change evaluate's pairs (config/schema.yaml); these 20
  # leave its 3 pairs as they are with 0.
  pairs: 20
  seed: 0
  samples: 10
render:
  pairs: 1
  up: y
  view: z
