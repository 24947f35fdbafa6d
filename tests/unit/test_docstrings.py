"""Tests of the shared docstring blocks (:mod:`rrvctl._docstrings`)."""

import pytest

from rrvctl._docstrings import fill_doc
from rrvctl.comfort import iso2631_wk
from rrvctl.tuning.studies import pareto_front


def test_placeholder_line_replaced_with_its_indentation():
    @fill_doc(block="a : int\n    The a [m].\n")
    def f():
        """Summary.

        Parameters
        ----------
        {block}
        b : int
        """

    assert f.__doc__.split("\n")[4:7] == [
        "        a : int",
        "            The a [m].",
        "        b : int",
    ]


def test_unknown_placeholder_raises():
    with pytest.raises(KeyError, match="other"):

        @fill_doc(block="x")
        def f():
            """{other}"""


def test_public_docstrings_have_no_placeholder_left():
    for func in (iso2631_wk, pareto_front):
        assert "{" + "signal_names}" not in func.__doc__
        assert "{" + "parallel}" not in func.__doc__
    assert "    inputs : str, optional\n" in iso2631_wk.__doc__
    assert "    scheduler : str or distributed.Client, optional\n" in pareto_front.__doc__
