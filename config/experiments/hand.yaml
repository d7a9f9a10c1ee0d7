# METU hand gestures. Run from the repository root:
#   snakemake --cores 2 --configfile config/experiments/hand.yaml
#   snakemake --cores 2 --configfile config/experiments/hand.yaml -- augmentation
#     (the augmented database hand-A, evaluated beside hand)
# Elsewhere, add a config file of your own after this one that sets
#   database: {name: hand, path: /path/to/hand}
database:
  name: hand
  path: ../shared/data/hand
segment:
  parts: 11
interpolate:
  pairs: []
  random_pairs: 3
  pairs_seed: 0
  frames: 7
evaluate:
  parts: [6]
  pairs: 20
  seed: 0
augment:
  pairs: 100
  seed: 0
  samples: 10
render:
  up: "y"
  view: "z"
