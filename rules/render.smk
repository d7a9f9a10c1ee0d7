# Pictures of the main part count: the segmentation, and per rendered pair a
# filmstrip, the methods side by side, a GIF, the parts' paths over the
# database, and a viewer page that plays the sequences' .glb files.


rule render_segmentation:
    input:
        aligned=upstream("align", "render", "aligned.npz"),
        segmentation=upstream("segment", "render", "segmentation.npz"),
    output:
        picture=report(
            f"{ROOT}/{{db}}/render/{{version}}/segmentation/segmentation.png",
            caption="../report/segmentation.rst",
            category="Pictures",
            subcategory="{db}",
        ),
        manifest=f"{ROOT}/{{db}}/render/{{version}}/segmentation/manifest.json",
    params:
        render=RENDER,
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/render/{{version}}/segmentation.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/render/{{version}}/segmentation.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/render_segmentation.py"


rule render_pair:
    input:
        unpack(render_inputs),
        viewer_script=viewer_script,
        aligned=upstream("align", "render", "aligned.npz"),
        segmentation=upstream("segment", "render", "segmentation.npz"),
    output:
        filmstrip=report(
            f"{ROOT}/{{db}}/render/{{version}}/{{source}}/{{target}}/filmstrip.png",
            caption="../report/filmstrip.rst",
            category="Pictures",
            subcategory="{db}",
        ),
        methods=report(
            f"{ROOT}/{{db}}/render/{{version}}/{{source}}/{{target}}/methods.png",
            caption="../report/methods.rst",
            category="Pictures",
            subcategory="{db}",
        ),
        gif=report(
            f"{ROOT}/{{db}}/render/{{version}}/{{source}}/{{target}}/sequence.gif",
            caption="../report/gif.rst",
            category="Pictures",
            subcategory="{db}",
        ),
        paths=report(
            f"{ROOT}/{{db}}/render/{{version}}/{{source}}/{{target}}/paths.png",
            caption="../report/paths.rst",
            category="Pictures",
            subcategory="{db}",
        ),
        viewer=report(
            directory(f"{ROOT}/{{db}}/render/{{version}}/{{source}}/{{target}}/viewer"),
            htmlindex="index.html",
            caption="../report/viewer.rst",
            category="Pictures",
            subcategory="{db}",
        ),
        timings=f"{ROOT}/{{db}}/render/{{version}}/{{source}}/{{target}}/timings.json",
        manifest=f"{ROOT}/{{db}}/render/{{version}}/{{source}}/{{target}}/manifest.json",
    params:
        render=RENDER,
        methods=INTERPOLATE["methods"],
        version=lambda wildcards: wildcards.version,
    log:
        f"{ROOT}/{{db}}/logs/render/{{version}}/{{source}}/{{target}}.log",
    benchmark:
        f"{ROOT}/{{db}}/logs/render/{{version}}/{{source}}/{{target}}.benchmark.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/render_pair.py"
