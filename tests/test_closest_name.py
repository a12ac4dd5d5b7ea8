"""`toon25d.core.closest_name`: the hint behind every "did you mean" message."""
from toon25d.core.closest_name import closest_name


def test_an_exact_name_is_its_own_closest():
    assert closest_name("front", ["front", "side", "back"]) == "front"


def test_a_typo_finds_the_name_meant():
    assert closest_name("frnot", ["front", "side", "back"]) == "front"
    assert closest_name("ear_k", ["ear_l", "ear_r", "head"]) in ("ear_l", "ear_r")


def test_case_counts_unless_ignored():
    assert closest_name("FRONT", ["front", "side"]) is None
    assert closest_name("FRONT", ["front", "side"], ignore_case=True) == "front"
    # The choice comes back as written, not lower-cased.
    assert closest_name("front", ["Front", "Side"], ignore_case=True) == "Front"


def test_nothing_close_is_none():
    assert closest_name("zzz", ["front", "side", "back"]) is None
    assert closest_name("zzz", ["front"], ignore_case=True) is None
    assert closest_name("front", []) is None


def test_choices_that_are_not_strings_are_skipped():
    assert closest_name("front", [1, None, ["front"], "fronts"]) == "fronts"
    assert closest_name("front", [1, None, ["front"]], ignore_case=True) is None
    assert closest_name("1", [1, 2]) is None


def test_a_word_that_is_not_a_string_is_compared_as_text():
    assert closest_name(12, ["12", "side"]) == "12"
    assert closest_name(12, ["12", "side"], ignore_case=True) == "12"
