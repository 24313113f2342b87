"""`eco-bag verify` says when the bag was made by other code than the checkout that verifies it."""

from eco_driver.bag.verify import revision_note

A = "a" * 40
B = "b" * 40


def test_same_clean_revision_gives_no_note():
    assert revision_note({"revision": A, "dirty": False}, {"revision": A, "dirty": False}) is None


def test_other_revision_is_named_with_both_hashes():
    note = revision_note({"revision": A, "dirty": False}, {"revision": B, "dirty": False})
    assert "recorded at revision aaaaaaaaaaaa, re-simulating at bbbbbbbbbbbb" in note
    assert note.endswith("a difference may come from the code, not from the drive")


def test_uncommitted_changes_on_either_side_are_named():
    assert "recording's checkout had uncommitted changes" in revision_note(
        {"revision": A, "dirty": True}, {"revision": A, "dirty": False})
    assert "this checkout has uncommitted changes" in revision_note(
        {"revision": A, "dirty": False}, {"revision": A, "dirty": True})


def test_unknown_revisions_are_said_plainly():
    assert "does not record the git revision" in revision_note(None, {"revision": A, "dirty": False})
    assert "not a git checkout" in revision_note({"revision": A}, {"revision": "unknown", "dirty": None})
