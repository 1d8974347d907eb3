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


def test_building_block_modules_reachable_from_the_package():
    import numpy as np

    C = flightsym.rotations.dcm_from_euler("321", [0.1, 0.2, 0.3])
    np.testing.assert_allclose(
        C, flightsym.rotations.C1(0.3) @ flightsym.rotations.C2(0.2) @ flightsym.rotations.C3(0.1), atol=1e-15
    )
    for name in ("kinematics", "rigidbody", "aero", "tables", "windaxes", "propulsion", "errors"):
        assert hasattr(flightsym, name)
