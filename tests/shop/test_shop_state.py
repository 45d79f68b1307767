"""The state: SHOP3's :mixed encoding order (newest fact first; an undone deletion comes back in
front), kept by every index, and restored exactly by the undo log."""

from planner.shop.state import State


def test_newest_first_and_undo_reinserts_in_front():
    """SHOP3's :mixed state (state-utils.lisp): pushnew puts new atoms first; retracting a delete re-pushes."""
    s = State([("on", "a", "b"), ("on", "c", "d"), ("clear", "a")])
    pi = s.index[("on", 2)]
    assert list(reversed(pi.all)) == [("on", "c", "d"), ("on", "a", "b")]
    mark = s.mark()
    s.delete(("on", "c", "d"))
    s.add(("on", "e", "f"))
    assert ("on", "c", "d") not in s and ("on", "e", "f") in s
    s.undo_to(mark)
    # SHOP3 retracts a deletion by pushing the atom back on the front of its predicate's list
    assert list(reversed(pi.all)) == [("on", "c", "d"), ("on", "a", "b")]
    s.delete(("on", "a", "b"))
    s.undo_to(mark)
    assert list(reversed(pi.all)) == [("on", "a", "b"), ("on", "c", "d")]
    # the per-argument index keeps the same relative order
    s.add(("on", "a", "z"))
    assert list(reversed(pi.args[0]["a"])) == [("on", "a", "z"), ("on", "a", "b")]


def test_nested_list_arguments_are_indexed_by_element():
    """Blocks-world goals (goal (on ?x ?y)) are found through the element index, in state order."""
    s = State([("goal", ("on", "a", "b")), ("goal", ("clear", "a")), ("goal", ("on", "c", "a"))])
    deep = s.index[("goal", 1)].deep
    assert list(deep[(0, 1)]["a"]) == [("goal", ("on", "a", "b")), ("goal", ("clear", "a"))]
    s.delete(("goal", ("on", "a", "b")))
    assert list(deep[(0, 1)]["a"]) == [("goal", ("clear", "a"))]


def test_adding_present_or_deleting_absent_atoms_is_not_logged():
    """As SHOP3: only real changes go on the undo log."""
    s = State([("p",)])
    mark = s.mark()
    s.add(("p",))
    s.delete(("q",))
    assert s.mark() == mark


def test_protection_counts_are_undone():
    """SHOP2 manual, protections: counts go up and down and are restored on backtracking."""
    s = State([("p",)])
    mark = s.mark()
    s.protect(("p",))
    s.protect(("p",))
    s.unprotect(("p",))
    assert s.protections == {("p",): 1}
    s.protect(("q", "x"), simple=False)
    assert ("q", "x") in s.complex_protections
    s.undo_to(mark)
    assert s.protections == {} and s.complex_protections == {}
