"""Rule provenance: the git commit, package versions and config of the run."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from pathlib import Path

from partmorph.io.artifacts import write_json
from partmorph.workflow.provenance import git_commit, package_versions
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk):
    write_json(
        smk.output.provenance,
        {
            "git_commit": git_commit(Path(smk.scriptdir)),
            "packages": package_versions(),
            "config": smk.params.config,
        },
    )
