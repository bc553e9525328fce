"""catalogs/README.md's tables are what the shipped files hold."""
from landscape.views.summary import readme_path, rewritten, summary


def test_the_shipped_catalogues_readme_is_made_from_the_files():
    text = open(readme_path()).read()
    assert rewritten(text) == text, "catalogs/README.md is stale: run python -m landscape.views.summary"
    assert summary() in text
