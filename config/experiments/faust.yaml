# FAUST registrations, 10 people x 10 poses. Run from the repository root:
#   snakemake --cores 2 --configfile config/experiments/faust.yaml
# Elsewhere, add a config file of your own after this one that sets
#   database: {name: faust, path: /path/to/faust}
database:
  name: faust
  path: ../shared/data/faust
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
render:
  up: "y"
  view: "z"
augment:
  pairs: 0  # no augmentation experiment for this database
