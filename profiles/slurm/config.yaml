# SLURM cluster profile (snakemake-executor-plugin-slurm; install with
# `pip install -e '.[cluster]'`). Every pair of the augmentation and of the
# evaluation is its own job, so they spread over the cluster:
#   snakemake --workflow-profile profiles/slurm \
#       --configfile config/experiments/scape.yaml -- augmentation
# Add your site's account and partition below (or on the command line with
# --default-resources slurm_account=... slurm_partition=...).
executor: slurm
jobs: 100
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
# Shared file systems can show a finished job's files late.
latency-wait: 60
default-resources:
  mem_mb: 4000
  runtime: 30
  # slurm_account: my_account
  # slurm_partition: my_partition
# Rules that need more (evaluate, augment_score) say so in their own
# `resources:`, so that any profile schedules them alike.
# The intersections job tests its shapes in one process per thread (8 on a
# local run with 8 cores). A job that asks for more CPUs than any node has
# waits for ever, so here it asks for one: raise it to your nodes' CPUs.
set-threads:
  intersections: 1
# Each augmentation pair's sampling and scoring go to the cluster as one job
# (Snakemake's group; a local run ignores groups): half the submissions, and
# the scoring starts on the node as soon as its samples exist. Where jobs
# are short and the queue slow (a database of 10^4 shapes, 1000 pairs),
# bundle several pairs per submission with a larger count.
groups:
  augment_sample: augment_pair
  augment_score: augment_pair
group-components:
  augment_pair: 1
