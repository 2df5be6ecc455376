"""Where coevo's config files are, and which groups and options they hold: what ``--help``
needs, without importing OmegaConf, numpy or the tasks (:mod:`coevo.config` does the rest)."""

from __future__ import annotations

from pathlib import Path


class ConfigError(ValueError):
    """A configuration that cannot run; the message is one line for the user."""


def conf_dir() -> Path:
    """The ``conf/`` folder: inside the package when installed from a wheel, else the checkout's."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "conf", here.parent / "conf"):
        if (candidate / "config.yaml").is_file():
            return candidate
    raise ConfigError(f"coevo's config folder conf/ was not found next to {here}")


def groups() -> dict[str, list[str]]:
    """Config groups and their options, read from ``conf/``."""
    root = conf_dir()
    return {
        d.name: sorted(p.stem for p in d.glob("*.yaml"))
        for d in sorted(root.iterdir())
        if d.is_dir() and any(d.glob("*.yaml"))
    }
