"""Every public function and class of the package is documented; __all__ names exist."""

import importlib
import inspect
import pkgutil

import flightsym


def iter_modules():
    for info in pkgutil.walk_packages(flightsym.__path__, "flightsym."):
        if info.name.startswith("flightsym._bundled") or info.name.endswith("__main__"):
            continue
        yield importlib.import_module(info.name)


def test_all_exports_exist_and_are_documented():
    missing_doc = []
    for mod in iter_modules():
        assert mod.__doc__, f"module {mod.__name__} has no docstring"
        for name in getattr(mod, "__all__", []):
            assert hasattr(mod, name), f"{mod.__name__}.__all__ lists {name!r}, which does not exist"
            obj = getattr(mod, name)
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and not inspect.getdoc(obj):
                missing_doc.append(f"{mod.__name__}.{name}")
    assert not missing_doc, f"undocumented public objects: {missing_doc}"
