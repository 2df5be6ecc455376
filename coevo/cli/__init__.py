"""The ``coevo`` command line (:mod:`coevo.cli.commands`): one module a command, each a thin
layer over the library (:mod:`coevo.api`)."""

from coevo.exports import lazy

__getattr__, __dir__ = lazy("coevo.cli", dict.fromkeys(("app", "main", "entry"), "commands"))
