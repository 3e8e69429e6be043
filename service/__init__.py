"""jawqc service: HTTP API, storage, jobs, reports and the CLI around ``core``."""
