"""Rule export: a sequence's frames as numbered mesh files."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from partmorph.io.artifacts import load_npz
from partmorph.io.export import write_frames
from partmorph.io.gltf import write_glb
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk):
    data = load_npz(smk.input.frames, "frames")
    write_frames(smk.output.frames, data["frames"], data["F"], smk.params.format)
    write_glb(smk.output.glb, data["frames"], data["F"])
