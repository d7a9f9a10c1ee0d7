# An overlay, not a database: issue 12's opt-in contact routes on a real
# database's evaluation, at its main part count only. Add it after the
# database's config, e.g.
#   snakemake --cores 2 --configfile config/experiments/scape.yaml \
#       config/experiments/contact-routes.yaml --until tables
# Every part of the method parts tries its shortest route through one other
# shape and keeps the one whose in-betweens self-intersect least (seconds
# per query; README, "--contact-routes"). The query's setting is part of the
# interpolate and evaluate versions, so these tables sit beside the default
# ones in results/<database>/tables/.
evaluate:
  parts: []
interpolate:
  contact_routes: 1
