"""The documentation: the README stays an entry point, links resolve, no tracker numbers.

The README holds what HUHR is, the setup, the apt Jazzy path, the layout, the node table and the
KPIs against the paper; everything else is in docs/, the history in CHANGELOG.md. Two facts that
other tests rely on are checked where they are documented: the node table against the fuzz
test's subscribers, and the restart bound of docs/faults.md against the fault test's.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
CHANGELOG = ROOT / "CHANGELOG.md"
PLANT = DOCS / "plant.md"
"""Written separately; linked from the README and docs/decisions.md before it may exist."""

MAX_README_LINES = 260
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
ISSUE = re.compile(r"\bissues? #?\d", re.IGNORECASE)


def _constant(test_file: str, name: str):
    """A module-level literal of a test file, read without importing it (and its stack)."""
    tree = ast.parse((ROOT / "tests" / test_file).read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise KeyError(f"{test_file}: {name}")


def _prose(page: Path) -> str:
    """The page's text with emphasis dropped and whitespace collapsed, so that a fact reads the
    same however its lines break."""
    return " ".join(page.read_text().replace("**", "").split())


def _pages() -> list[Path]:
    return [README, *sorted(DOCS.glob("*.md"))]


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    text = heading.strip().lower().replace("`", "")
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    text = re.sub(r"```.*?```", "", page.read_text(), flags=re.DOTALL)
    return {_slug(m.group(1)) for m in re.finditer(r"^#{1,6} (.+)$", text, re.MULTILINE)}


def _relative_links(page: Path) -> list[str]:
    text = re.sub(r"```.*?```", "", page.read_text(), flags=re.DOTALL)
    return [t for t in LINK.findall(text) if not re.match(r"[a-z][a-z0-9+.-]*:", t)]


def test_readme_is_an_entry_point() -> None:
    lines = README.read_text().splitlines()
    assert len(lines) <= MAX_README_LINES, len(lines)


def test_readme_setup_is_make_demo_and_make_test() -> None:
    text = README.read_text()
    blocks = re.findall(r"```bash\n(.*?)```", text, re.DOTALL)
    make = [line.split("#")[0].strip() for block in blocks for line in block.splitlines() if line.startswith("make")]
    assert make == ["make demo", "make test"], make


def test_every_relative_link_resolves() -> None:
    pages = _pages()
    assert len(pages) > 1, "no docs/*.md"
    for page in pages:
        for target in _relative_links(page):
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            assert dest.exists(), f"{page.relative_to(ROOT)}: {target}"
            if anchor and dest.suffix == ".md":
                assert anchor in _anchors(dest), f"{page.relative_to(ROOT)}: {target} (no such heading)"


def test_plant_page() -> None:
    """The simulated plant's page is linked from the README and the decisions, and documents every
    shipped profile and every key of a plant file."""
    from huhr_sim_bridge.plant import _SECTIONS, shipped_plants

    linked_from = [p for p in _pages() if any(t.partition("#")[0].endswith("plant.md") for t in _relative_links(p))]
    assert {README, DOCS / "decisions.md"} <= set(linked_from), linked_from
    text = PLANT.read_text()
    assert all(f"`{name}`" in text for name in shipped_plants())
    assert all(f"`{section}.{key}`" in text for section, keys in _SECTIONS.items() for key in keys)


@pytest.mark.parametrize("page", [README, CHANGELOG, *sorted(DOCS.glob("*.md"))], ids=lambda p: str(p.relative_to(ROOT)))
def test_no_issue_numbers(page: Path) -> None:
    hits = [line for line in page.read_text().splitlines() if ISSUE.search(line)]
    assert not hits, hits


def test_node_table_lists_each_nodes_inputs() -> None:
    subscribers = _constant("test_fuzz_inputs.py", "SUBSCRIBERS")
    rows = {}
    for line in README.read_text().splitlines():
        m = re.match(r"\| `(\w+)` \(", line)
        if m:
            rows[m.group(1)] = line.split("|")[2]  # the "subscribes" column
    for node in ("mode_switcher", "cpg", "hip_pd", "allocator"):
        assert node in rows, sorted(rows)
        listed = set(re.findall(r"`([\w/]+)`", rows[node]))
        inputs = {topic for topic, nodes in subscribers.items() if node in nodes}
        assert inputs <= listed, (node, inputs - listed)
        assert listed == inputs or "(watchdog only)" in rows[node], (node, listed - inputs)


def test_documented_resume_bound() -> None:
    bound = _constant("test_faults.py", "RESUME_STEP_BOUND")
    text = _prose(DOCS / "faults.md")
    assert f"no hip target moves more than {bound} rad per 20 ms step" in text
    assert "the bound on the jump in `hip_targets` at a restart is 0 rad" in text


def test_node_table_is_the_graph() -> None:
    """The README's node table names each node of huhr_core.graph with its package and
    executable, every input it waits for and every output it publishes."""
    from huhr_core.graph import BRIDGE, CONTROLLERS

    rows = {}
    for line in README.read_text().splitlines():
        m = re.match(r"\| `(\w+)` \((\w+), `(\w+)`\)", line)
        if m:
            cells = line.split("|")
            rows[m.group(1)] = (m.group(2), m.group(3), set(re.findall(r"`([\w/]+)`", cells[2])),
                                set(re.findall(r"`([\w/]+)`", cells[3])))
    for node in (*CONTROLLERS, BRIDGE):
        name = "sim_bridge" if node is BRIDGE else node.name
        assert name in rows, sorted(rows)
        package, executable, subscribes, publishes = rows[name]
        assert (package, executable) == (node.package, node.executable), name
        assert set(node.inputs) | set(node.operator) <= subscribes, (name, set(node.inputs) - subscribes)
        assert set(node.outputs) <= publishes, (name, set(node.outputs) - publishes)


@pytest.mark.parametrize("page", [README, DOCS / "jazzy-apt.md"], ids=lambda p: p.name)
def test_pip_pins_in_the_docs_are_the_pinned_ones(page: Path) -> None:
    pins = dict(re.findall(r"^([A-Za-z0-9_.-]+)==(\S+)", (ROOT / "requirements" / "requirements.txt").read_text(), re.M))
    quoted = re.findall(r"\b([A-Za-z0-9_.-]+)==([0-9][\w.]*)", page.read_text())
    assert quoted, f"{page.name} quotes no pins"
    for name, version in quoted:
        assert pins.get(name) == version, f"{page.name}: {name}=={version}, requirements.txt pins {pins.get(name)}"
