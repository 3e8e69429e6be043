"""One module per ``jawqc`` subcommand: ``add_arguments(parser)`` and ``run(args) -> int``."""
