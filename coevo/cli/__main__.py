from coevo.cli.commands import entry

entry()
