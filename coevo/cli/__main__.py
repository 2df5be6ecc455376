from coevo.cli import entry

entry()
