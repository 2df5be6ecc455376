"""``coevo report``: the page renders, links nothing outside itself, escapes what comes from a
results folder, shows the numbers of summary.csv, and the commands that recreate the runs; and a
real browser lays it out (skipped without chromium)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest
from synthetic_runs import build_figures, make_run, make_tree

from coevo.analysis import draw, report
from coevo.analysis.plot import analyse, make_figures
from coevo.analysis.report import commands, write_report
from coevo.analysis.report_tables import SUMMARY_SHOWN, number


class _Tables(HTMLParser):
    """The cells of the table with a given id, row by row."""

    def __init__(self, table_id: str) -> None:
        super().__init__()
        self.table_id, self.inside, self.rows, self.cell = table_id, False, [], None

    def handle_starttag(self, tag, attrs):
        if tag == "table" and dict(attrs).get("id") == self.table_id:
            self.inside = True
        elif self.inside and tag == "tr":
            self.rows.append([])
        elif self.inside and tag == "td":
            self.cell = ""

    def handle_endtag(self, tag):
        if tag == "table":
            self.inside = False
        elif self.inside and tag == "td":
            self.rows[-1].append(self.cell)
            self.cell = None

    def handle_data(self, data):
        if self.cell is not None:
            self.cell += data


def summary_cells(html: str) -> list[list[str]]:
    parser = _Tables("summary-table")
    parser.feed(html)
    return [row for row in parser.rows if row]


def read_summary(path: Path) -> pd.DataFrame:
    frame = pd.read_csv(path, dtype={"gen_to_90": "Int64"})
    text = ["label", "variant", "variant_label", "same_as", "note"]
    frame[text] = frame[text].astype(object).fillna("")
    return frame


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    root = make_tree(tmp_path_factory.mktemp("results"))
    make_run(root, "hand_learn", 0, {"structure.candidates": 5}, shift=0.1)
    return root


@pytest.fixture(scope="module")
def page(tree: Path) -> str:
    path = write_report(tree, dpi=40)
    assert path == tree / "report.html"
    return path.read_text()


def _outside_data_uris(html: str) -> str:
    return re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "", html)


def test_page_is_self_contained(page: str) -> None:
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    rest = _outside_data_uris(page)
    assert "http" not in rest and "<script" not in rest and "<link" not in rest
    assert "url(" not in rest and "@import" not in rest
    sources = re.findall(r'src="([^"]*)"', page)
    assert len(sources) == 5 and all(s.startswith("data:image/png;base64,") for s in sources)
    hrefs = re.findall(r'href="([^"]*)"', page)
    assert hrefs and all(h.startswith("#") for h in hrefs)  # only links within the page


def shown_columns(summary) -> list[str]:
    """The summary columns a page shows: all of SUMMARY_SHOWN, but the optimum's only where some
    group has one."""
    known = summary.notna().any()
    return [c for c, _ in SUMMARY_SHOWN if c not in ("optimum", "final_of_optimum") or known[c]]


def test_page_numbers_equal_summary_csv(tree: Path, page: str, tmp_path: Path) -> None:
    make_figures(tree, out=tmp_path, dpi=40)
    summary = read_summary(tmp_path / "summary.csv")
    cells = summary_cells(page)
    columns = shown_columns(summary)
    assert len(columns) == len(SUMMARY_SHOWN) - 2  # no optimum in this tree: no such columns
    assert len(cells) == len(summary) == 4
    for row, (_, expected) in zip(cells, summary.iterrows(), strict=True):
        assert row == [number(expected[c], c) for c in columns]
    assert "0.5000" in cells[0]  # evolve_learn's final mean, by hand: (0.4 + 0.5 + 0.6) / 3


def test_page_has_configs_differences_and_commands(tree: Path, page: str) -> None:
    assert "structure.candidates" in page and "paper default" in page
    assert "code digest" in page and "synthetic (9 runs)" in page
    lines = commands(analyse(tree))
    settings = "ga.generations=8 ga.fitness_episodes=3 ga.mutation_off_after=6"
    assert lines == [
        f"coevo sweep case=evolve_learn,hand_fixed seeds=0-2 {settings}",
        f"coevo sweep case=hand_learn seeds=0-1 {settings}",
        f"coevo run case=hand_learn seed=0 structure.candidates=5 {settings}",
    ]
    for line in lines:
        assert line in page


def render(analysis, figures, dpi: int) -> str:
    """The report page of ``analysis`` with its (stem, task, Figure) ``figures`` as PNG."""
    pngs = [(stem, task, draw.png_bytes(fig, dpi)) for stem, task, fig in figures]
    return report.page(analysis)(pngs)


def test_text_from_a_results_folder_is_escaped(tmp_path: Path) -> None:
    make_run(tmp_path, "hand_fixed", 0)
    make_run(tmp_path, "hand_fixed", 1, {"ga.sampling": "<script>alert(1)</script>"})
    analysis = analyse(tmp_path)
    html = render(analysis, build_figures(analysis), dpi=30)
    assert "<script>alert" not in html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html


def test_report_to_a_folder_is_an_error(tree: Path, tmp_path: Path) -> None:
    from coevo.analysis import AnalysisError

    with pytest.raises(AnalysisError, match="is a folder"):
        write_report(tree, out=tmp_path)


def test_report_into_an_unwritable_place_is_one_analysis_error(tree: Path, tmp_path: Path) -> None:
    from coevo.analysis import AnalysisError

    blocker = tmp_path / "a_file"
    blocker.write_text("")
    with pytest.raises(AnalysisError, match="a_file is not a folder"):
        write_report(tree, out=blocker / "sub" / "report.html")
    assert blocker.read_text() == ""


def test_page_says_when_the_seeds_are_too_few_to_differ(page: str) -> None:
    """The synthetic tree has 3 seeds a group: no pair can reach p < 0.05; the page says so
    under the family lines, and the comparison tables show each pair's floor."""
    assert '<ul class="legend">' in page
    assert "the smallest p_holm a pair can get with its seeds, whatever the data" in page
    assert "no pair (of 3) can reach p &lt; 0.05" in page
    assert "<th>floor</th>" in page
    assert "too few seeds: p_holm &gt;= " in page


def _style(page: str) -> str:
    return re.sub(r"\s+", " ", page[page.index("<style>") : page.index("</style>")])


def test_the_wide_tables_are_made_to_fit(page: str) -> None:
    """The summary and comparison tables carry class ``data``: a smaller font, tighter cells,
    headers that wrap and group names that wrap anywhere, inside a box that scrolls
    sideways if they are still wider (a 1280 px window has about 1180 px for them)."""
    style = _style(page)
    assert "table.data { font-size: 0.8em; }" in style
    assert "table.data th { white-space: normal;" in style
    assert "table.data td.text { overflow-wrap: anywhere; }" in style
    assert "#summary-table td:first-child { min-width: 16ch; max-width: 34ch; }" in style
    assert ".wide { overflow-x: auto;" in style
    assert '<div class="wide">\n<table id="summary-table" class="data">' in page
    comparisons = page[page.index('<h2 id="comparisons">') : page.index('<h2 id="groups">')]
    assert comparisons.count('<table class="data">') == comparisons.count("<table")
    assert comparisons.count('<div class="wide">') == comparisons.count("<table")


_MEASURE = """<script>
window.addEventListener('load', () => {
  const t = document.getElementById('summary-table');
  const pre = document.createElement('pre');
  pre.id = 'measured';
  pre.textContent = [document.documentElement.scrollWidth, window.innerWidth,
    Math.round(t.getBoundingClientRect().width), t.parentElement.clientWidth,
    t.parentElement.scrollWidth].join(' ');
  document.body.appendChild(pre);
});
</script>"""


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium is not installed")
def test_the_summary_table_fits_a_1280_px_window(tmp_path: Path) -> None:
    """A tree with long group names (variants of two keys): in a 1280 px window the summary
    table is no wider than its box, which does not scroll, and the page does not either. The
    measuring script is added to a copy (the page itself has none)."""
    root = make_tree(tmp_path / "results")
    for case in ("evolve_learn", "hand_learn"):
        for seed in (0, 1, 2):
            changes = {"structure.search": "exact", "structure.candidates": 5}
            make_run(root, case, seed, changes, shift=0.05)
    html = tmp_path / "measured.html"
    html.write_text(write_report(root, dpi=30).read_text().replace("</body>", _MEASURE + "</body>"))
    profile = tempfile.mkdtemp(dir=tmp_path)
    done = subprocess.run(
        ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={profile}", "--window-size=1280,2000", "--virtual-time-budget=3000",
         "--dump-dom", html.as_uri()],
        capture_output=True, text=True, timeout=120, env={**os.environ, "HOME": str(tmp_path)},
    )  # fmt: skip
    found = re.search(r'<pre id="measured">([\d ]+)</pre>', done.stdout)
    assert found, done.stderr[-2000:]
    page_width, window, table, box, scrolled = map(int, found.group(1).split())
    assert window == 1280 and page_width <= window
    assert table <= box and scrolled <= box


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium is not installed")
def test_a_real_browser_lays_the_page_out(page: str, tmp_path: Path) -> None:
    """Headless chromium with its network features off loads the page; the screenshot has the
    page's content (not a blank or an error page)."""
    import matplotlib.image as mpimg

    html = tmp_path / "report.html"
    html.write_text(page)
    shot = tmp_path / "shot.png"
    profile = tempfile.mkdtemp(dir=tmp_path)
    done = subprocess.run(
        [
            "chromium",
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={profile}",
            f"--screenshot={shot}",
            "--window-size=1400,3000",
            html.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "HOME": str(tmp_path)},
    )
    assert shot.exists(), done.stderr
    image = mpimg.imread(shot)
    assert image.shape[:2] == (3000, 1400)
    dark = (image[..., :3].mean(axis=2) < 0.5).mean()
    assert 0.005 < dark < 0.5  # text and figures on a white page


def test_the_trajectory_caption_is_the_tasks_own(tmp_path: Path) -> None:
    """Fig. 4's caption says what the task's figure draws (its docstring's first paragraph):
    heights and tilt for lifting, paths and the distance to the goal for navigation."""
    from conftest import TINY
    from typer.testing import CliRunner

    from coevo.cli import app

    said = {}
    for task in ("lifting", "navigation"):
        out, html = tmp_path / task, tmp_path / f"{task}.html"
        args = ["run", f"simulator={task}", "case=hand_learn", *TINY, "--out", str(out), "-q"]
        assert CliRunner().invoke(app, [*args, "-t", "1"]).exit_code == 0
        assert CliRunner().invoke(app, ["report", str(out), "-o", str(html)]).exit_code == 0
        found = re.findall(
            r"<strong>fig4_trajectory</strong>\. ([^<]*)</figcaption>", html.read_text()
        )
        (said[task],) = found
    assert "tilt" in said["lifting"] and "distance to the goal" not in said["lifting"]
    assert "distance to the goal" in said["navigation"] and "tilt" not in said["navigation"]
    assert said["navigation"].startswith("Fig. 4. One episode of a final champion")
