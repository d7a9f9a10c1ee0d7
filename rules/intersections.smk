# Which parts of which shapes self-intersect: computed once per database and
# read by every query job, whose paths avoid them where the query says so
# (the method parts by default, the others with avoid_self_intersecting).
# libigl's test holds the GIL, so the job tests its shapes in as many forked
# processes as it has threads: 8, or --cores where that is smaller. The SLURM
# profile asks for one CPU (set-threads), since a job that asks for more than
# any node has waits for ever: raise it there to your nodes' CPUs.


rule intersections:
    input:
        aligned=upstream("align", "intersections", "aligned.npz"),
        segmentation=upstream("segment", "intersections", "segmentation.npz"),
    output:
        intersections=f"{ROOT}/{{db}}/intersections/{{version}}/intersections.npz",
        summary=f"{ROOT}/{{db}}/intersections/{{version}}/summary.json",
        manifest=f"{ROOT}/{{db}}/intersections/{{version}}/manifest.json",
    params:
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/intersections/{{version}}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/intersections/{{version}}.benchmark.tsv"
    threads: 8
    conda:
        ENV
    script:
        "../scripts/intersections.py"
