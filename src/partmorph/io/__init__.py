"""Files: meshes, databases, label files, artifacts, exported sequences and
glTF. Only this layer, the command line and the rule scripts touch files."""
