"""Files: meshes, databases, label files, artifacts, exported sequences and
glTF. The maths touches no file (`tests/test_layers.py`): what it reads and
writes, and what it keeps (`DiskCache`), goes through here; `present/` and
`workflow/` write their own outputs (pictures, pages, manifests) through
this layer's atomic writers."""
