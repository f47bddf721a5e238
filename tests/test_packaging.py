"""The install ships every subpackage: pytest imports the checkout, so a package missing from
pyproject.toml would pass the tests and break `pip install . && harp-nlp ...`."""
import tomllib

from conftest import ROOT


def test_every_subpackage_is_installed():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "harp_nlp").rglob("__init__.py")}
    assert found == listed
