"""Public names are documented (numpydoc-style docstrings on every exported object)."""

import inspect

import railmj


def test_every_public_name_has_a_docstring():
    missing = []
    for name in railmj.__all__:
        obj = getattr(railmj, name)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            doc = inspect.getdoc(obj) or ""
            if len(doc.strip()) < 20:
                missing.append(name)
    assert not missing, f"undocumented public names: {missing}"


def test_public_names_resolve():
    for name in railmj.__all__:
        assert hasattr(railmj, name), name
