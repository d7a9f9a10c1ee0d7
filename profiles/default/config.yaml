# Picked up automatically by snakemake (workflow profile).
cores: all
# A killed run is resumed: outputs of interrupted jobs are recomputed.
rerun-incomplete: true
printshellcmds: true
