"""Build-time pieces of the docs site (mkdocs hooks), so that no table is retyped:

- ``<!-- coevo:config -->`` becomes the configuration reference, read from the config schema
  (`coevo.config.describe`): every key, its type, default and meaning, the method's keys and
  then each task's ``simulator.*`` keys;
- ``<!-- coevo:commands -->`` becomes the command reference, read from the command line itself
  (`coevo.cli.reference`): what ``coevo COMMAND --help`` prints, every option with its help and
  default, and the examples;
- ``<!-- coevo:csv PATH -->`` becomes a Markdown table of the CSV file at ``PATH`` (relative to
  ``docs/``), optionally ``<!-- coevo:csv PATH col1,col2 -->`` for some columns only;
- ``<!-- coevo:claims PATH [key=value,...] -->`` becomes the table of a campaign's claims
  (``claims.csv``, docs/campaigns.md), its rows filtered by column values, and
  ``<!-- coevo:verdicts PATH [key=value,...] -->`` the same rows as sentences
  (`coevo.campaigns.render`): every number of a campaign page comes from its committed table;
- ``<!-- coevo:methods NAME -->`` becomes the table of campaign NAME's methods (its file), and
  ``<!-- coevo:summary PATH [key=value,...] -->`` a campaign's ``summary.csv`` (mean and IQM).
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

DOCS = Path(__file__).resolve().parent
KINDS = "config|commands|csv|claims|verdicts|methods|summary"
# a mark is a line of its own (one quoted in a sentence stays text)
MARK = re.compile(rf"^<!-- coevo:({KINDS})(?: (\S+))?(?: (\S+))? -->$", re.MULTILINE)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def config_reference() -> str:
    from coevo import tasks
    from coevo.config.describe import keys
    from coevo.config.schema import Config

    header = ["key", "type", "default", "meaning"]
    method = [k for k in keys(Config) if not k.key.startswith("simulator.")]
    out = ["### The method's keys", "", _table(header, [[f"`{k.key}`", k.type, f"`{k.default}`",
           k.help] for k in method])]  # fmt: skip
    for name in tasks.names():
        task = tasks.get(name)
        if not task.params.__module__.startswith("coevo."):
            continue  # a plug-in task installed here documents itself (coevo tasks NAME)
        rows = [[f"`{k.key}`", k.type, f"`{k.default}`", k.help]
                for k in keys(task.params, "simulator.")]  # fmt: skip
        out += ["", f"### `simulator={name}`", "", task.description, "", _table(header, rows)]
    return "\n".join(out)


def csv_table(path: str, columns: str | None) -> str:
    with open(DOCS / path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    if columns:
        keep = [header.index(c) for c in columns.split(",")]
        header = [header[i] for i in keep]
        body = [[row[i] for i in keep] for row in body]
    return _table(header, body)


def claims(kind: str, path: str, where: str | None) -> str:
    import pandas as pd

    from coevo.campaigns import render

    rows = render.select(pd.read_csv(DOCS / path), where)
    if rows.empty:
        raise ValueError(f"<!-- coevo:{kind} {path} {where} -->: no row matches")
    if kind == "summary":
        return render.summary(rows)
    return render.markdown(rows) if kind == "claims" else render.sentences(rows)


def on_page_markdown(markdown: str, **_) -> str:
    def replace(match: re.Match) -> str:
        kind, arg, columns = match.groups()
        if kind in ("claims", "verdicts", "summary"):
            return claims(kind, arg, columns)
        if kind == "methods":
            from coevo.campaigns import render, spec

            return render.methods(spec.load([f"campaign={arg}"]))
        if kind == "commands":
            from coevo.cli.reference import markdown as commands_reference

            return commands_reference()
        return config_reference() if kind == "config" else csv_table(arg, columns)

    return MARK.sub(replace, markdown)
