"""coevo._typer: typer's option values coerced without pydantic give what typer's own coercion
gives, value for value and error for error, for every option of every command."""

from __future__ import annotations

from pathlib import Path

import pytest
import typer.main
from typer import _click, _coercion, core

from coevo import _typer
from coevo.cli import app

VALUES = {
    str: ["loky", "", "a b", "é", "-x"],
    int: ["0", "12", "012", "-3", "+5", " 5", "5_0", "3.0", "1e3", "x", "", "99999", 7, 0, -1],
    bool: [True, False, "true", "0"],
    Path: ["outputs", "/tmp", "", ".", "a/../b", Path("outputs"), Path("/proc/nope")],
    list[str]: [("case=hand_fixed", "seed=3"), (), ("x",), ["a=1"]],
}


def _params():
    command = typer.main.get_command(app)
    for name, sub in [("coevo", command), *command.commands.items()]:
        for param in sub.params:
            if param.type_descriptor.annotation in VALUES:
                yield name, sub, param


def _outcome(runtime, value, param, ctx):
    try:
        return "value", runtime.coerce(value, param=param, ctx=ctx)
    except Exception as exc:  # typer's BadParameter: compare the message
        return "error", type(exc).__name__, str(exc)


@pytest.mark.parametrize(("name", "command", "param"), list(_params()), ids=lambda x: str(x))
def test_plain_coercion_is_typers(name, command, param) -> None:
    assert _typer.install() and getattr(core.build_runtime_param, "coevo_plain", False)
    ctx = _click.Context(command)
    plain = core.build_runtime_param(param.type_descriptor)
    full = _coercion.build_runtime_param(param.type_descriptor)  # typer's, with pydantic
    assert type(plain).__name__ == "Plain"  # every option of coevo's takes the plain path
    for value in VALUES[param.type_descriptor.annotation]:
        assert _outcome(plain, value, param, ctx) == _outcome(full, value, param, ctx), value


def test_a_plain_value_needs_no_adapter() -> None:
    """The point of it: a plain value builds no pydantic adapter; another one does, once."""
    _typer.install()
    command = typer.main.get_command(app).commands["run"]
    ctx = _click.Context(command)
    threads = next(p for p in command.params if p.name == "threads")
    runtime = core.build_runtime_param(threads.type_descriptor)
    assert runtime.coerce("3", param=threads, ctx=ctx) == 3 and runtime.full == []
    assert runtime.coerce(" 3", param=threads, ctx=ctx) == 3 and len(runtime.full) == 1
    assert runtime.coerce("+4", param=threads, ctx=ctx) == 4 and len(runtime.full) == 1


def test_another_typer_is_left_as_it_is() -> None:
    """If typer's coercion classes change shape, install() does nothing rather than break."""
    import dataclasses

    from typer import _param_types

    @dataclasses.dataclass(frozen=True)
    class Other:
        parameter_info: object
        annotation: object

        def _coerce_value(self, value, ctx):  # another signature
            return value

    assert _typer._as_expected(_coercion.RuntimeParam, _param_types.coerce_cli_path)
    assert not _typer._as_expected(Other, _param_types.coerce_cli_path)
    assert not _typer._as_expected(_coercion.RuntimeParam, lambda value, info: value)
