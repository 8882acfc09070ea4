"""The generated entry module of a compiled law (tvblf_cli/laws/entry.py)."""

from __future__ import annotations

import dataclasses
import importlib.util
import sys

from tvblf_cli.laws import abi, entry, source


def _entry_text(tmp_path, names):
    law = tmp_path / "law.py"
    law.write_text("def control(q, model):\n    return q\n")
    src = source.load_file(law)
    slots = [entry._Slot("kp", "_ps[0]")]
    return src, entry.generate(src, names, 7, 0, [], slots, [], 16, 20, 1, 0, 1, 1)


def test_an_entry_module_imports_in_a_process_that_never_loaded_its_law(tmp_path, monkeypatch):
    """numba's cache index of a law (or of a kit overload) names the entry modules its argument types came from and
    imports them when a later process reads it; such an import must not fail because that process runs another law
    (it did: KeyError from by_key, reported as 'numba cannot compile control')."""
    src, text = _entry_text(tmp_path, ["q", "model"])
    other = dataclasses.replace(src, key="tvblf_law_never_loaded_0123")
    text = text.replace(repr(src.key), repr(other.key))
    path = tmp_path / "tvblf_entry_test_unloaded.py"
    path.write_text(text)
    spec = importlib.util.spec_from_file_location("tvblf_entry_test_unloaded", path)
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "tvblf_entry_test_unloaded", module)
    spec.loader.exec_module(module)
    assert module._control is None


def test_the_model_type_is_shared_not_defined_per_entry_module(tmp_path):
    """The kit's overloads are cached with the type of `model` in their signature: a class defined in each generated
    module would tie that cache to one entry module (see abi.Model)."""
    _, text = _entry_text(tmp_path, ["q", "model"])
    assert "namedtuple('Model'" not in text and "namedtuple(\"Model\"" not in text
    assert "import Model" in text or "Model," in text
    assert abi.Model._fields == ("fn", "mp", "dp", "addrs")
