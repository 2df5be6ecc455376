"""coevo's errors: every error raised on purpose is a [`CoevoError`][], one line for the user;
the command line exits with its ``code`` (2: bad input, nothing was written; 1: work was attempted
and failed or could not go on)."""

from __future__ import annotations


class CoevoError(Exception):
    """An error the user can act on; ``str(error)`` is one line."""

    code = 2


class ConfigError(CoevoError, ValueError):
    """A configuration that cannot run."""


class SweepError(CoevoError, ValueError):
    """A sweep that cannot be planned or started."""


class ResultsError(CoevoError, ValueError):
    """A results folder that cannot be used or written."""


class TaskError(CoevoError, ValueError):
    """A task that cannot be found, loaded or run."""


class AnalysisError(CoevoError, ValueError):
    """Results that cannot be read, filtered or drawn."""


class OptimumError(CoevoError, ValueError):
    """An optimum search that cannot run."""


class RunBusy(CoevoError, RuntimeError):
    """Another process is writing this run folder right now."""

    code = 1


class Stopped(CoevoError, RuntimeError):
    """Work that began and cannot go on (a full disk); what is complete is kept."""

    code = 1


class RunsFailed(CoevoError, RuntimeError):
    """Some runs of a sweep failed (the others are kept; the same command retries them)."""

    code = 1


class BenchError(CoevoError, RuntimeError):
    """A measurement that could not be taken."""

    code = 1
