# Cat poses (deformation transfer). Run from the repository root:
#   snakemake --cores 2 --configfile config/experiments/cat.yaml
# Elsewhere, add a config file of your own after this one that sets
#   database: {name: cat, path: /path/to/cat}
database:
  name: cat
  path: ../shared/data/cat
segment:
  parts: 5
interpolate:
  pairs: []
  random_pairs: 3
  pairs_seed: 0
  frames: 7
evaluate:
  parts: []
  pairs: 20
  seed: 0
render:
  up: "y"
  view: "x"
augment:
  pairs: 0  # no augmentation experiment for this database
