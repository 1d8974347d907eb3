"""``docs/equations.md`` stays true: it equals the output of ``docs/make_equation_index.py``.

If this fails after editing docstrings, regenerate: ``python docs/make_equation_index.py``.
"""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _script():
    spec = importlib.util.spec_from_file_location(
        "make_equation_index", ROOT / "docs" / "make_equation_index.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_committed_equation_index_is_current():
    mod = _script()
    assert (ROOT / "docs" / "equations.md").read_text(encoding="utf-8") == mod.render(), (
        "docs/equations.md is stale; run: python docs/make_equation_index.py"
    )


def test_citation_parser_expands_ranges_and_lists():
    mod = _script()
    found = [
        n
        for m in mod.CITATION.finditer("see eqs. 2.3-2.5, eq. 2.57 and eqs. 2.72, 2.73, 2.76.")
        for n in mod._numbers(m.group(1))
    ]
    assert found == [3, 4, 5, 57, 72, 73, 76]
    assert mod._section(113) == "2.7.1 Wind axes" and mod._section(999) == "other"


def test_every_layer_page_exists():
    for page in (
        "core",
        "building_blocks",
        "model",
        "analysis",
        "design",
        "surfaces",
        "conventions",
        "equations",
    ):
        text = (ROOT / "docs" / f"{page}.md").read_text(encoding="utf-8")
        assert text.startswith("# "), page
