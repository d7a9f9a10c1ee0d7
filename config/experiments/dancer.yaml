# Samba dancer (articulated mesh animation). Run from the repository root:
#   snakemake --cores 2 --configfile config/experiments/dancer.yaml
# Elsewhere, add a config file of your own after this one that sets
#   database: {name: dancer, path: /path/to/dancer}
database:
  name: dancer
  path: ../shared/data/dancer
segment:
  parts: 7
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
