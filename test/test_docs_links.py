"""The README and docs/ link both ways, and every relative link and anchor resolves: a reader
gets from the README to any page, and from any page back, by the links alone."""

from __future__ import annotations

from pathlib import Path
import re

import pytest

REPO = Path(__file__).resolve().parents[1]
PAGES = [REPO / 'README.md', REPO / 'CHANGELOG.md', *sorted((REPO / 'docs').glob('*.md'))]
LINK = re.compile(r'(?<!!)\[[^\]]*\]\(([^)\s]+)\)|!\[[^\]]*\]\(([^)\s]+)\)')


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to dashes."""
    text = re.sub(r'[`*]', '', heading.strip().lower())
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def anchors(page: Path) -> set[str]:
    text = re.sub(r'```.*?```', '', page.read_text(), flags=re.S)
    return {slug(m.group(1)) for m in re.finditer(r'^#+ (.+)$', text, re.M)}


def links(page: Path) -> list[str]:
    text = re.sub(r'```.*?```', '', page.read_text(), flags=re.S)
    text = re.sub(r'`[^`\n]*`', '', text)
    return [a or b for a, b in LINK.findall(text)]


@pytest.mark.parametrize('page', PAGES, ids=lambda p: p.name)
def test_every_relative_link_and_anchor_resolves(page):
    for target in links(page):
        if re.match(r'[a-z]+://', target):
            continue
        path, _, anchor = target.partition('#')
        dest = (page.parent / path).resolve() if path else page
        assert dest.exists(), f'{page.name}: link to {target}: no such file'
        if anchor and dest.suffix == '.md':
            assert anchor in anchors(dest), f'{page.name}: link to {target}: no such heading'


def test_the_readme_and_every_docs_page_link_both_ways():
    readme = {(REPO / t.partition('#')[0]).resolve() for t in links(REPO / 'README.md')}
    for page in sorted((REPO / 'docs').glob('*.md')):
        assert page.resolve() in readme, f'README.md does not link to docs/{page.name}'
        back = {(page.parent / t.partition('#')[0]).resolve() for t in links(page)}
        assert (REPO / 'README.md').resolve() in back, f'docs/{page.name} has no link back'


def test_the_readme_is_for_the_first_ten_minutes():
    assert len((REPO / 'README.md').read_text().splitlines()) <= 300


def test_no_issue_numbers_in_the_docs_and_the_code():
    pattern = re.compile(r'issue [0-9]+', re.I)
    roots = ['README.md', 'docs', 'contact_path_teach', 'bench', 'tools', 'config', 'launch']
    for root in roots:
        base = REPO / root
        files = [base] if base.is_file() else [p for p in base.rglob('*') if p.is_file()
                                               and '__pycache__' not in p.parts]
        for f in files:
            try:
                text = f.read_text()
            except UnicodeDecodeError:
                continue
            m = pattern.search(text)
            assert m is None, f'{f.relative_to(REPO)}: {m.group()!r}'
