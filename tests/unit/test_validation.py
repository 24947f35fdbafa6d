"""The shared checks of user values."""

import numpy as np
import pytest

from rrvctl._validation import entry, float_array
from rrvctl.exceptions import ParameterError


def test_float_array_converts_and_copies_only_when_asked():
    values = np.array([1.0, 2.0])
    assert float_array(values, "unused") is values
    copied = float_array(values, "unused", copy=True)
    assert copied is not values
    np.testing.assert_array_equal(copied, values)
    np.testing.assert_array_equal(float_array([1, 2], "unused"), [1.0, 2.0])


def test_float_array_message_names_the_value_and_fields():
    with pytest.raises(ParameterError, match=r"^`lower` must be numbers; got \['a'\]$"):
        float_array(["a"], "`{name}` must be numbers; got {value!r}", name="lower")
    with pytest.raises(ParameterError, match=r"^got str$"):
        float_array("abc", "got {kind}", kind="str")


def test_entry_lists_the_valid_names():
    table = {"carbody.z": 1, "carbody.pitch": 2}
    assert entry(table, "carbody.pitch", "signal") == 2
    with pytest.raises(
        ParameterError, match=r"^unknown signal 'x'; valid: carbody\.z, carbody\.pitch$"
    ):
        entry(table, "x", "signal")
    with pytest.raises(ParameterError, match=r"^unknown output 'x'; valid: a, b$"):
        entry(table, "x", "output", valid=("a", "b"))
