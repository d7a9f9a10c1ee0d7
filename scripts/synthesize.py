"""Rule synthesize: generate an articulated family as a directory of meshes."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # noqa: F821 (the checkout's library)

from partmorph.artifacts import atomic_directory, write_json  # noqa: E402
from partmorph.meshio import write_mesh  # noqa: E402
from partmorph.synthetic import articulated_family  # noqa: E402
from partmorph.workflow import stage  # noqa: E402

smk = snakemake  # noqa: F821
with stage(smk) as log:
    family = articulated_family(**smk.params.generate)
    with atomic_directory(smk.output.meshes) as tmp:
        for name, V in zip(family.names, family.X, strict=True):
            write_mesh(tmp / f"{name}.ply", V, family.F)
    write_json(
        smk.output.truth,
        {
            name: [int(v) for v in (family.labels == k).nonzero()[0]]
            for k, name in enumerate(family.part_names)
        },
    )
    log.info("%d shapes of %d vertices", *family.X.shape[:2])
