"""Rule provenance: the git commit, package versions and config of the run."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # noqa: F821 (the checkout's library)

from pathlib import Path  # noqa: E402

from partmorph.artifacts import write_json  # noqa: E402
from partmorph.provenance import git_commit, package_versions  # noqa: E402
from partmorph.workflow import stage  # noqa: E402

smk = snakemake  # noqa: F821
with stage(smk):
    write_json(
        smk.output.provenance,
        {
            "git_commit": git_commit(Path(smk.scriptdir)),
            "packages": package_versions(),
            "config": smk.params.config,
        },
    )
