# Picked up automatically by snakemake (workflow profile).
cores: all
# A killed run is resumed: outputs of interrupted jobs are recomputed.
rerun-incomplete: true
# A finished version folder is never redone in place: its version already
# names its parameters, code and inputs, so recorded params, code or
# software env are no reason to rerun it (nor a newer input: inputs are
# ancient(), and a changed one is reported; see rules/common.smk).
rerun-triggers: [input]
printshellcmds: true
# A failed job's log (the error that names the file or value) on the
# terminal, not only its path.
show-failed-logs: true
