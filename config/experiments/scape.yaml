# SCAPE: 71 poses of one actor. Run from the repository root:
#   snakemake --cores 2 --configfile config/experiments/scape.yaml
#   snakemake --cores 2 --configfile config/experiments/scape.yaml -- augmentation
#     (the augmented database scape-A, evaluated beside scape)
# Elsewhere, add a config file of your own after this one that sets
#   database: {name: scape, path: /path/to/scape}
database:
  name: scape
  path: ../shared/data/scape
segment:
  parts: 9
interpolate:
  pairs: []
  random_pairs: 3
  pairs_seed: 0
  frames: 7
evaluate:
  parts: [2, 5]
  pairs: 20
  seed: 0
augment:
  pairs: 100
  seed: 0
  samples: 10
render:
  up: "x"
  view: "-y"
