"""Rule export: a sequence's frames as numbered mesh files."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # noqa: F821 (the checkout's library)

from partmorph.artifacts import load_npz  # noqa: E402
from partmorph.export import write_frames  # noqa: E402
from partmorph.gltf import write_glb  # noqa: E402
from partmorph.workflow import stage  # noqa: E402

smk = snakemake  # noqa: F821
with stage(smk):
    data = load_npz(smk.input.frames, "frames")
    write_frames(smk.output.frames, data["frames"], data["F"], smk.params.format)
    write_glb(smk.output.glb, data["frames"], data["F"])
