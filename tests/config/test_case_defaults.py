"""The default config of a case of a task, built from the schema alone: what composing the case
gives (the schema is the only home of defaults; conf/ picks groups)."""

from __future__ import annotations

import pytest

from coevo.config import CASES, compose
from coevo.config.case_defaults import defaults, defaults_or_none
from coevo.errors import ConfigError, TaskError


@pytest.mark.parametrize("task", ["lifting", "navigation"])
@pytest.mark.parametrize("case", list(CASES))
def test_the_schemas_defaults_are_what_composing_gives(case, task):
    assert defaults(case, task) == compose([f"case={case}", f"simulator={task}"])


def test_unknown_cases_and_tasks():
    with pytest.raises(ConfigError, match="case=nope is unknown"):
        defaults("nope", "lifting")
    with pytest.raises(TaskError, match=r"simulator\.name=nowhere is unknown"):
        defaults("evolve_learn", "nowhere")
    assert defaults_or_none("evolve_learn", "nowhere") is None


def test_a_copy_each_time():
    a = defaults("evolve_learn", "lifting")
    a["ga"]["trials"] = 1
    assert defaults("evolve_learn", "lifting")["ga"]["trials"] == 100
