"""The reference pages: the commands' page is their --help, the README's pointers exist, and no text
names a measurement by a working session instead of by what and when it measured."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_commands_page_is_every_commands_help():
    from mogx.commands import page

    assert (ROOT / "docs" / "commands.md").read_text() == page(), "regenerate: python -m mogx.commands > docs/commands.md"


def test_the_readmes_pointers_exist():
    readme = (ROOT / "README.md").read_text()
    for path in re.findall(r"`((?:docs|mogx|tests|benchmarks|experiments)/[\w./-]+)`", readme):
        assert (ROOT / path).exists(), path


def test_no_text_names_a_session():
    texts = [ROOT / "README.md", *(ROOT / "docs").rglob("*.md"), *(ROOT / "mogx").rglob("*.py"),
             *(p for p in (ROOT / "benchmarks").rglob("*") if p.is_file() and p.suffix in (".py", ".md", ".sh", ".json"))]
    named = [f"{p.relative_to(ROOT)}: {m.group(0)}" for p in texts
             for m in re.finditer(r"session[ _-]?\d+", p.read_text(), re.I)]
    assert not named, named[:10]
