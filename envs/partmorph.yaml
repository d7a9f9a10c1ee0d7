# Conda environment of every rule (snakemake --use-conda). The rule scripts
# import partmorph from the repository's src/, so only its dependencies are
# here: pyproject.toml's, pinned alike, and its `workflow` extra (snakemake,
# which runs the scripts); tests/test_environment.py checks both ways.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - qdldl==0.1.9.post1
      - faiss-cpu==1.16.1
      - trimesh==5.2.5
      - pymeshlab==2025.7.post1
      - libigl==2.6.3
      - pyyaml==6.0.4
      - pytetwild==0.4.2
      - pyvista==0.49.3
      - vtk==9.7.2
      - matplotlib==3.11.2
      - pillow==13.0.0
      - pygltflib==1.16.5
      - snakemake==9.27.1
