"""`toon25d.core.hex_color`: hex text <-> colors, and the readers and writers that go through it."""
import argparse
import itertools

import numpy as np
import pytest

from toon25d.authoring.edit_colors import json_color, parse_color
from toon25d.authoring.edit_error import EditError
from toon25d.cli.cmd_render import parse_color as parse_background
from toon25d.core import ModelError, parse_model
from toon25d.core.hex_color import format_hex_color, parse_hex_color

from factory import two_view_doc


# ---- analytic values -----------------------------------------------------------------------------

def test_known_colors_read_as_k_over_255():
    assert parse_hex_color("#ff0000").tolist() == [1.0, 0.0, 0.0, 1.0]
    assert parse_hex_color("#00ff0080").tolist() == [0.0, 1.0, 0.0, 128 / 255]
    assert parse_hex_color("#0000FF").tolist() == [0.0, 0.0, 1.0, 1.0]  # upper case too
    assert parse_hex_color("#123456").tolist() == [0x12 / 255, 0x34 / 255, 0x56 / 255, 1.0]
    assert parse_hex_color("#ffffff00")[3] == 0.0


def test_known_colors_write_as_rounded_8_bits():
    assert format_hex_color([1.0, 0.0, 0.0, 1.0]) == "#ff0000"  # alpha 255 left out
    assert format_hex_color([1.0, 0.0, 0.0, 0.5]) == "#ff000080"  # 127.5 rounds half to even: 128
    assert format_hex_color([1.0, 0.0, 0.0, 1.0], alpha=True) == "#ff0000ff"
    assert format_hex_color([1.0, 0.0, 0.0, 0.5], alpha=False) == "#ff0000"
    assert format_hex_color([0.2, 0.4, 0.6]) == "#336699"  # three channels: no alpha to write
    # Half to even, as Python's round: 0.5/255 -> 0, 1.5/255 -> 2, 2.5/255 -> 2.
    assert format_hex_color([0.5 / 255, 1.5 / 255, 2.5 / 255], alpha=False) == "#000202"


# ---- round trips ---------------------------------------------------------------------------------

@pytest.mark.parametrize("alpha", [True, None])
def test_every_8_bit_value_round_trips(alpha):
    for k in range(256):
        text = format_hex_color([k / 255, (255 - k) / 255, (k * 7 % 256) / 255, k / 255], alpha=alpha)
        back = parse_hex_color(text)
        assert np.array_equal(np.round(back * 255), [k, 255 - k, k * 7 % 256, k])
        assert format_hex_color(back, alpha=alpha) == text


def test_text_round_trips_in_lower_case():
    rng = np.random.default_rng(3)
    for _ in range(200):
        digits = "".join(rng.choice(list("0123456789abcdefABCDEF"), size=int(rng.choice([6, 8]))))
        text = "#" + digits
        assert format_hex_color(parse_hex_color(text), alpha=len(digits) == 8) == text.lower()


# ---- bad inputs ----------------------------------------------------------------------------------

@pytest.mark.parametrize("text", ["", "#", "ff0000", "#ff000", "#ff00000", "#ff0000000", "##ff0000", " #ff0000",
                                  "#ff0000 ", "#gg0000", "#ff 000", "#\uff10\uff10\uff10\uff10\uff10\uff10",
                                  "#+f0000", "#0x0000"])
def test_anything_else_is_refused_with_what_was_expected(text):
    with pytest.raises(ValueError, match=r"expected '#rrggbb' or '#rrggbbaa', got "):
        parse_hex_color(text)


# ---- the callers' own rules, kept apart ------------------------------------------------------------

def test_the_source_reader_refuses_what_the_parser_refuses_at_its_path():
    doc = two_view_doc()
    doc["parts"][0]["color"] = "#ff000"
    with pytest.raises(ModelError, match=r"parts.*color.*expected '#rrggbb' or '#rrggbbaa', got '#ff000'"):
        parse_model(doc)
    doc["parts"][0]["color"] = "#FF000080"
    assert parse_model(doc).parts[0].color.tolist() == [1.0, 0.0, 0.0, 128 / 255]


def test_the_editor_prompt_allows_spaces_and_a_missing_hash():
    for text in ("#ff000080", " ff000080 ", "##ff000080"):
        assert parse_color(text).tolist() == [1.0, 0.0, 0.0, 128 / 255]
    with pytest.raises(EditError, match=r"color: expected #rrggbb or #rrggbbaa, got '#ff00'"):
        parse_color("#ff00")


def test_the_background_option_allows_transparent_and_a_missing_hash():
    assert parse_background("transparent") == (0.0, 0.0, 0.0, 0.0)
    assert parse_background("None") == (0.0, 0.0, 0.0, 0.0)
    for text in ("#33669980", "33669980"):
        got = parse_background(text)
        assert got == (0x33 / 255, 0x66 / 255, 0x99 / 255, 0x80 / 255)
        assert all(type(v) is float for v in got)
    for text in ("##336699", " #336699", "#3366"):
        with pytest.raises(argparse.ArgumentTypeError, match="expected #rrggbb, #rrggbbaa or transparent"):
            parse_background(text)


def test_the_editor_writes_hex_only_where_8_bits_hold_the_color():
    for q in itertools.product([0, 1, 127, 128, 254, 255], repeat=2):
        c = np.array([q[0], q[1], 7, q[1]]) / 255.0
        assert json_color(c) == format_hex_color(c)
        assert parse_hex_color(json_color(c)).tolist() == c.tolist()
    off = np.array([0.5, 0.25, 0.125, 1.0])  # 0.5 * 255 = 127.5: not 8 bits
    assert json_color(off) == [0.5, 0.25, 0.125, 1.0]
