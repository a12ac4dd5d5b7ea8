"""A refused bake's code and figures (exporter/bake_limits.py): the library says what lowers it in
its own terms, and only the command line's advice (cli/advice.py) puts that in flags."""
import pickle

import pytest

from factory import two_view_doc
from toon25d.cli.advice import advised
from toon25d.core import parse_model
from toon25d.exporter import BakeOptions, GridOptions
from toon25d.exporter.bake_limits import BAKE_LIMIT_CODES, BakeLimitError, check_bake


def _refused(monkeypatch, limit, **grid):
    monkeypatch.setenv("TOON25D_MEMORY_LIMIT", limit)
    model = parse_model(two_view_doc(), source="x.toon.json")
    with pytest.raises(BakeLimitError) as info:
        check_bake(model, BakeOptions(grid=GridOptions(**grid)))
    return info.value


def test_too_much_memory_has_its_figures_and_no_flags(monkeypatch):
    e = _refused(monkeypatch, "8G", step=1, roll="on")
    assert e.code == "too-much-memory" and e.code in BAKE_LIMIT_CODES
    assert e.limit == 8 << 30 and e.needed > e.limit and e.cells == 23_457_600 and e.step == 1.0 and e.roll_axis
    assert e.source == "x.toon.json" and e.data["hint"] == e.hint
    assert "--" not in str(e)
    assert str(e).endswith("; a coarser grid step than 1, no roll axis (roll 'off') or fewer vertices lowers it")
    # The command line's words: the flags in place of the library's phrases, the rest as it is.
    assert advised(e.reason).endswith("; a coarser --step than 1, --roll off or fewer vertices lowers it")
    assert advised(e.reason)[:100] == str(e)[:100]


def test_too_many_cells(monkeypatch):
    e = _refused(monkeypatch, "1000T", step=1, roll="on")
    assert (e.code, e.cells, e.max_cells) == ("too-many-cells", 23_457_600, (1 << 24) - 1)
    assert str(e).endswith("can count; a coarser grid step than 1 or no roll axis (roll 'off') lowers it")
    assert advised(e.reason).endswith("can count; a coarser --step or --roll off lowers it")


def test_the_code_and_data_cross_processes(monkeypatch):
    """A batch's workers pass the reason back pickled: its code and data come with it."""
    e = _refused(monkeypatch, "1000T", step=1, roll="on")
    reason = pickle.loads(pickle.dumps(e.reason))
    assert reason == e.reason and reason.code == "too-many-cells" and reason.data == e.data
    again = pickle.loads(pickle.dumps(e))
    assert (again.code, again.cells, again.source, str(again)) == (e.code, e.cells, e.source, str(e))
    assert advised("a reason with no code") == "a reason with no code"
