"""The install ships every subpackage: pytest imports the checkout, so a package missing from
pyproject.toml would pass the tests and break `pip install . && harp-nlp ...`."""
import tomllib
from pathlib import Path

from conftest import ROOT


def test_every_subpackage_is_installed():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "harp_nlp").rglob("__init__.py")}
    assert found == listed


def test_the_licence_file_is_the_mit_licence_the_readme_and_pyproject_name():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License\n") and "Permission is hereby granted, free of charge" in text
    assert tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["license"] == {"text": "MIT"}
    assert "[MIT licence](LICENSE)" in (ROOT / "README.md").read_text()


#: The layers, lowest first (CONTRIBUTING.md, "The layering rule"); a module imports only its
#: own layer and the layers below. ``planning`` sits above ``studies`` (it calls the tension
#: optimiser), ``cli`` and ``view`` on top.
LAYERS = {"errors": 0, "options": 0, "limits": 0, "deprecations": 0, "c": 0, "model": 1, "solvers": 2,
          "studies": 3, "planning": 4, "cli": 5, "view": 5, "schemas": 0}


def _layer_of(parts: tuple[str, ...]) -> int | None:
    return LAYERS.get(parts[0]) if parts else None


def test_imports_only_point_down_the_layers():
    import ast

    up = []
    for path in sorted((ROOT / "harp_nlp").rglob("*.py")):
        parts = path.relative_to(ROOT / "harp_nlp").with_suffix("").parts
        here = _layer_of(parts if len(parts) > 1 else (parts[0],))
        if here is None:                                       # harp_nlp/__init__.py, __main__.py
            continue
        package = parts[:-1] if path.name != "__init__.py" else parts[:-1]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package[:len(package) - (node.level - 1)] if node.level > 1 else package
                target = (*base, *(node.module or "").split(".")) if node.module else base
                target = tuple(t for t in target if t)
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [node.module] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
                target = next((tuple(n.split(".")[1:]) for n in names if n and n.startswith("harp_nlp.")), ())
            else:
                continue
            there = _layer_of(target)
            if there is not None and there > here:
                up.append(f"{path.relative_to(ROOT)}:{node.lineno} imports {'.'.join(target)}")
    assert up == []


def test_the_tests_need_no_cache_plugin_and_no_fixed_missing_folder():
    """``-p no:cacheprovider`` (read-only CI) has no ``request.config.cache``, and a fixed path
    such as /nonexistent exists on machines where a tool's HOME points at it: a test makes its
    own directories under ``tmp_path``."""
    here = Path(__file__).name
    found = [f"{p.name}:{k}" for p in sorted((ROOT / "tests").glob("*.py")) if p.name != here
             for k, line in enumerate(p.read_text().splitlines(), 1)
             if "config.cache" in line or "/nonexistent" in line]
    assert found == []


def test_a_renamed_name_is_an_error_in_the_tests_outside_the_alias_tests():
    """pyproject's filterwarnings turns the package's DeprecationWarnings into errors, so that no
    test calls an old name by accident; an alias test asks for the warning (pytest.warns)."""
    import harp_nlp
    import pytest
    from harp_nlp import errors

    rules = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["filterwarnings"]
    assert "error:.* is deprecated, use .* instead:DeprecationWarning" in rules
    with pytest.raises(DeprecationWarning, match="harp_nlp.payload_batch is deprecated, use harp_nlp.solve_batch"):
        harp_nlp.payload_batch
    errors._WARNED.clear()                                     # (it warns once per process)
    with pytest.deprecated_call():                             # the alias still works where asked for
        assert harp_nlp.payload_batch is harp_nlp.solve_batch


#: Test files that check the old names on purpose (the alias tests).
ALIAS_TESTS = {"test_contract.py", "test_packaging.py"}


def test_the_tests_use_todays_names():
    import ast

    from harp_nlp.deprecations import FUNCTIONS

    old = []
    for path in sorted((ROOT / "tests").glob("*.py")):
        if path.name in ALIAS_TESTS:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module == "harp_nlp":
                names = [a.name for a in node.names]
            elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "harp_nlp":
                names = [node.attr]
            old += [f"{path.name}:{node.lineno} harp_nlp.{n}" for n in names if n in FUNCTIONS]
    assert old == []
