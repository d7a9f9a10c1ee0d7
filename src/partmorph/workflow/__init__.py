"""The workflow's glue: the pipeline of stages, each rule script's stage
bookkeeping, and provenance (stage versions, manifests, `latest`)."""
