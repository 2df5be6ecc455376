"""The docs show the code that runs: every file of the worked example in docs/adding-a-task.md is
exactly the file in examples/corridor/."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_adding_a_task_shows_the_example_files_exactly():
    doc = (ROOT / "docs" / "adding-a-task.md").read_text()
    # a paragraph starting with the file's path, then the next code block
    pattern = r"^`examples/corridor/([^`]+)`.*?^```(?:python|toml)\n(.*?)^```"
    shown = re.findall(pattern, doc, re.S | re.M)
    assert {name for name, _ in shown} == {
        "pyproject.toml",
        "coevo_corridor/__init__.py",
        "coevo_corridor/kernel.py",
        "coevo_corridor/reference.py",
    }
    for name, code in shown:
        assert code == (ROOT / "examples" / "corridor" / name).read_text(), name


def shown_commands(page: str) -> list[str]:
    """The ``coevo`` command lines of a page's bash blocks, in order, comments dropped."""
    doc = (ROOT / "docs" / page).read_text()
    lines = []
    for block in re.findall(r"^```bash\n(.*?)^```", doc, re.S | re.M):
        for line in block.splitlines():
            line = line.split("  #")[0].strip()
            if line.startswith("coevo "):
                lines.append(line)
    return lines


def test_every_command_of_getting_started_runs_as_shown(tmp_path, monkeypatch):
    """Each command the getting-started page shows, in its order, on a small config (the
    overrides of tests/conftest.py appended to every command that runs the method), exits 0;
    and so does its Python example."""
    import shlex

    from conftest import SMALL
    from typer.testing import CliRunner

    from coevo.cli import app

    commands = shown_commands("getting-started.md")
    assert [c.split()[1] for c in commands] == ["run", "run", "run", "sweep", "plot"]
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    for line in commands:
        args = shlex.split(line)[1:]
        if args[0] in ("run", "sweep"):
            args += SMALL
        result = runner.invoke(app, args)
        assert result.exit_code == 0, f"{line}: {result.output}"
    assert (tmp_path / "outputs" / "figures" / "summary.csv").exists()
    doc = (ROOT / "docs" / "getting-started.md").read_text()
    (code,) = re.findall(r"^```python\n(.*?)^```", doc, re.S | re.M)
    small = ", ".join(repr(s) for s in SMALL)
    code = code.replace('["seeds=0-4"]', f'["seeds=0-1", {small}]')
    assert "seeds=0-1" in code
    exec(compile(code, "getting-started.md", "exec"), {})


def test_the_citation_file_names_the_paper_and_this_version():
    import yaml

    from coevo.version import __version__

    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["version"] == __version__  # bumped with the package
    paper = cff["preferred-citation"]
    assert paper["year"] == 2006 and "CEC 2006" in paper["collection-title"]
    assert [a["family-names"] for a in paper["authors"]] == [
        "Farahmand", "Nili Ahmadabadi", "Lucas", "Araabi"]  # fmt: skip
    readme = (ROOT / "README.md").read_text()
    assert "CEC 2006" in readme and len(readme.splitlines()) <= 200


def test_the_headline_numbers_are_the_held_out_table():
    """README's headline on the best hybrid is the held-out table's rows, rounded as printed."""
    import csv

    rows = list(csv.DictReader((ROOT / "docs" / "data" / "headline_heldout.csv").open()))
    readme = (ROOT / "README.md").read_text().replace("\n", " ")
    for row in rows:
        text = (f"seeds {row['seeds']}: {float(row['mean_a']):.3f} against "
                f"{float(row['mean_b']):.3f}, p = {float(row['p_wilcoxon']):.2f}")  # fmt: skip
        assert text in readme, text
        assert float(row["p_wilcoxon"]) > 0.05  # "no difference shown" is what the row says


def test_the_site_lets_wide_tables_and_code_blocks_scroll():
    """docs/stylesheets/extra.css, listed in mkdocs.yml, gives tables and code blocks their own
    horizontal scroll (mkdocs-material otherwise squeezes or cuts wide ones)."""
    import yaml

    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    (css,) = config["extra_css"]
    text = (ROOT / "docs" / css).read_text()
    rules = dict(
        re.findall(r"([^{}/]+?)\s*\{([^{}]*)\}", re.sub(r"/\*.*?\*/", "", text, flags=re.S))
    )
    rules = {" ".join(k.split()): v for k, v in rules.items()}
    assert "overflow-x: auto" in rules[".md-typeset__scrollwrap, .md-typeset table:not([class])"]
    assert "overflow-x: auto" in rules[".md-typeset pre > code"]
    assert "word-break: normal" in rules[".md-typeset table:not([class]) code"]


def prose(path: Path) -> list[str]:
    """The hand-written lines of a docs page: no code block, table row, heading or docs mark."""
    lines, fenced = [], False
    for line in path.read_text().splitlines():
        if line.startswith("```"):
            fenced = not fenced
            continue
        if fenced or line.lstrip().startswith(("|", "<!--", "#", "![")):
            continue
        lines.append(line)
    return lines


def test_the_campaign_pages_type_no_number_by_hand():
    """docs/campaigns.md, "Claims written from data": the comparison pages print their numbers
    through the docs marks, from the committed claims tables; the prose says what they mean."""
    # a decimal, a p-value, or a share (the levels of intervals and tests aside)
    number = re.compile(
        r"(?<![\w.-])[-+]?\d+\.\d+|\bp = |(?<![\d.])(?!(?:99|98|95|90|80|5) ?%)\d+ ?%"
    )
    for page in ("alternatives.md", "beyond.md"):
        typed = [line for line in prose(ROOT / "docs" / page) if number.search(line)]
        assert not typed, f"{page}: {typed[:3]}"


# The README's campaign claims: (campaign, task, statistic, method a, method b), tuned.
README_CLAIMS = [
    ("beyond", "lifting", "final_mean", "prior_exact", "paper"),
    ("beyond", "lifting", "final_mean", "prior_exact", "evolve_fixed"),
    ("beyond", "navigation", "final_mean", "prior_exact", "evolve_fixed"),
    ("beyond", "lifting", "auc", "prior_exact", "evolve_fixed"),
]


def test_the_readmes_claims_are_rows_of_the_claims_tables():
    """Each campaign claim of the README is its row's sentence (coevo.campaigns.render), so a
    number cannot be mistyped and a sentence cannot say more than its row."""
    import pandas as pd

    from coevo.campaigns import render

    readme = " ".join((ROOT / "README.md").read_text().replace("- ", " ").split())
    for campaign, task, statistic, a, b in README_CLAIMS:
        t = pd.read_csv(ROOT / "docs" / "data" / "campaigns" / campaign / "claims.csv")
        row = t[(t.task == task) & (t.statistic == statistic) & (t.setting == "tuned")
                & (t.method_a == a) & (t.method_b == b)]  # fmt: skip
        assert len(row) == 1
        assert render.sentence(next(row.itertuples())) in readme
