"""Every dynamic_reconfigure .cfg against its settings dataclass: the same parameters, the
dataclass's defaults (which the .cfg imports: the one home of each default), each inside the
range the .cfg gives it."""

import glob
import os
import sys
import types
from dataclasses import asdict

import pytest

from rl2.nav.mode_switcher import SwitcherSettings
from rl2.nav.recovery_selector import SelectorSettings

CFG_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "cfg")
SETTINGS = {"ModeSwitcher.cfg": SwitcherSettings, "RecoverySelector.cfg": SelectorSettings}


def cfg_parameters(path):
    """{name: (default, lo, hi, enum values or None)} as the .cfg declares them (run with a stub generator)."""
    added = {}

    class Gen:
        def add(self, name, _type, _level, _doc, default=None, lo=None, hi=None, edit_method=""):
            added[name] = (default, lo, hi, edit_method or None)

        def const(self, name, _type, value, _doc):
            return value

        def enum(self, consts, _doc):
            return tuple(consts)

        def generate(self, *_):
            return 0

    stub = types.ModuleType("dynamic_reconfigure.parameter_generator_catkin")
    stub.ParameterGenerator, stub.double_t, stub.str_t, stub.int_t, stub.bool_t = Gen, "double", "str", "int", "bool"
    saved = sys.modules.get(stub.__name__)
    sys.modules[stub.__name__] = stub
    try:
        with pytest.raises(SystemExit):
            exec(compile(open(path).read(), path, "exec"), {"__name__": "__main__", "__file__": path})
    finally:
        if saved is None:
            del sys.modules[stub.__name__]
        else:
            sys.modules[stub.__name__] = saved
    return added


def test_every_cfg_has_its_dataclass():
    assert sorted(os.path.basename(p) for p in glob.glob(os.path.join(CFG_DIR, "*.cfg"))) == sorted(SETTINGS)


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_cfg_parameters_are_the_dataclass_fields_with_its_defaults(name):
    params = cfg_parameters(os.path.join(CFG_DIR, name))
    defaults = asdict(SETTINGS[name]())
    assert set(params) == set(defaults)
    for field, (default, lo, hi, enum) in params.items():
        assert default == defaults[field], field
        if enum is not None:
            assert default in enum, field
        else:
            assert lo <= default <= hi, field
