"""One module per `coop-landing` subcommand: add_arguments(parser) and run(args)."""
