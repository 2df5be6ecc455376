"""The ``coevo`` command line ([`coevo.cli.commands`][]): one module a command, each a thin
layer over the library ([`coevo.api`][])."""

from coevo.exports import lazy

__getattr__, __dir__ = lazy("coevo.cli", dict.fromkeys(("app", "main", "entry"), "commands"))
