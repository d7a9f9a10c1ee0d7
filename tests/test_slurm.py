"""The augmentation on a real SLURM cluster (`tests/cluster/slurm-up` makes one).

Marked `slurm`: part of the suite (minutes), and `python -m pytest -m slurm`
runs it alone.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, required
from test_workflow import SNAKEFILE, data_artifacts, override, snakemake

pytestmark = pytest.mark.slurm

SLURM_UP = "tests/cluster/slurm-up installs and starts a one-node cluster"

# A small augmentation: 12 shapes, 3 pairs of 2 samples each, 4 admitted.
SMALL = {
    "database": {"generate": {"shapes": 12}},
    "augment": {"pairs": 3, "seed": 0, "samples": 2, "admit_count": 4},
    "evaluate": {"pairs": 1},
    "interpolate": {"random_pairs": 0},
}


@pytest.fixture(scope="module")
def cluster() -> None:
    """A SLURM cluster with a node that takes jobs; skips (fails under CI) if none."""
    for tool in ("sbatch", "squeue", "sinfo"):
        required(shutil.which(tool) is not None, f"no `{tool}` ({SLURM_UP})")
    try:
        sinfo = subprocess.run(
            ["sinfo", "-h", "-o", "%t"],
            capture_output=True,
            text=True,
            timeout=30,
        )
        states = sinfo.stdout.split() if sinfo.returncode == 0 else []
        answer = sinfo.stdout + sinfo.stderr
    except subprocess.TimeoutExpired:
        states, answer = [], "sinfo timed out"
    required(
        any(s.rstrip("*") in ("idle", "mix") for s in states),
        f"no idle SLURM node ({SLURM_UP}); sinfo said: {answer.strip()!r}",
    )


def slurm_run(workdir: Path, configfile: str) -> str:
    """Run the augmentation through profiles/slurm; returns the Snakemake log."""
    command = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE)]
    command += ["--directory", str(workdir)]
    command += ["--workflow-profile", str(ROOT / "profiles" / "slurm")]
    # No accounting database on the test cluster: follow the jobs with squeue
    # (its MinJobAge keeps finished jobs listed), and look soon and often.
    command += ["--slurm-status-command", "squeue"]
    command += ["--slurm-init-seconds-before-status-checks", "2"]
    command += ["--slurm-keep-successful-logs"]
    command += ["--configfile", configfile, "--", "augmentation"]
    # Each job runs `<this python> -m snakemake` on the node with this
    # environment (sbatch --export=ALL): the same venv first on PATH.
    env = {**os.environ}
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    # The plugin waits for ever while its status command fails (e.g. sacct
    # without accounting): a bound, rather than a CI run that never ends.
    result = subprocess.run(
        command, capture_output=True, text=True, env=env, timeout=900
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    (log,) = (workdir / ".snakemake" / "log").glob("*.snakemake.log")
    return log.read_text()


def test_every_pair_is_its_own_slurm_job_and_the_data_equal_a_local_run(
    cluster, tmp_path
):
    local, remote = tmp_path / "local", tmp_path / "slurm"
    local.mkdir()
    remote.mkdir()
    snakemake(local, "augmentation", "--configfile", override(local, "small", SMALL))
    log = slurm_run(remote, override(remote, "small", SMALL))

    # The Snakemake log: one SLURM job per Snakemake job or group job (whose
    # Snakemake ID is a UUID), each its own ID.
    submitted = re.findall(
        r"Job (\S+) has been submitted with SLURM jobid (\d+) \(log: (.+)\)\.", log
    )
    slurm_ids = [slurm_id for _, slurm_id, _ in submitted]
    assert submitted and len(set(slurm_ids)) == len(slurm_ids)
    assert len({job for job, _, _ in submitted}) == len(submitted)
    (run_id,) = re.findall(r"SLURM run ID: (\S+)", log)

    # SLURM's own record: exactly those jobs under the run's name, each
    # COMPLETED on a node.
    squeue = subprocess.run(
        ["squeue", "--states=all", "-h", "--name", run_id, "-o", "%i|%T|%N"],
        capture_output=True,
        text=True,
        check=True,
    )
    jobs = {
        slurm_id: (state, node)
        for slurm_id, state, node in (
            line.split("|", 2) for line in squeue.stdout.splitlines()
        )
    }
    assert sorted(jobs, key=int) == sorted(slurm_ids, key=int)
    assert all(state == "COMPLETED" and node for state, node in jobs.values())

    # Every pair's sampling and scoring ran together as one SLURM job of its
    # own (the profile's group augment_pair, one pair per job), whose SLURM
    # log (written on the node) shows both rules running for that pair.
    augment = remote / "results" / "humanoid" / "augment" / "latest"
    pairs = json.loads((augment / "pairs" / "pairs.json").read_text())["pairs"]
    assert len(pairs) == SMALL["augment"]["pairs"]
    texts = {slurm_id: Path(path).read_text() for _, slurm_id, path in submitted}
    per_pair = []
    for pair in pairs:
        wildcards = f"source={pair['source']}, target={pair['target']}"
        (slurm_id,) = [
            slurm_id
            for slurm_id, text in texts.items()
            if wildcards in text and "augment_sample:" in text
        ]
        for rule in ("augment_sample", "augment_score"):
            assert f"rule {rule}:" in texts[slurm_id], texts[slurm_id]
        per_pair.append(slurm_id)
    assert len(set(per_pair)) == len(pairs)
    # No pair's rule ran anywhere else.
    for slurm_id, text in texts.items():
        if slurm_id not in per_pair:
            assert "augment_sample:" not in text and "augment_score:" not in text

    # And the data are the local run's, byte for byte.
    expected, got = data_artifacts(local), data_artifacts(remote)
    assert sorted(got) == sorted(expected)
    assert [name for name in expected if got[name] != expected[name]] == []
    assert any(name.startswith("humanoid-A/") for name in got)
