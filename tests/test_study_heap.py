"""The study's frozen heap (report/study.py): objects are kept out of the collector's passes during
the study only, a caller's own frozen objects stay frozen, and garbage made of frozen objects is
still collected once the study ends."""

import gc
import weakref

from puu_pin.report.study import frozen_heap


class _Node:
    pass


def test_the_heap_is_frozen_during_the_study_only_and_its_garbage_collected_after():
    assert gc.get_freeze_count() == 0
    a, b = _Node(), _Node()
    a.other, b.other = b, a  # a cycle: only the collector frees it
    gone = weakref.ref(a)
    with frozen_heap() as freeze:
        frozen = gc.get_freeze_count()
        assert frozen > 0
        c = _Node()
        freeze()
        assert gc.get_freeze_count() > frozen
        del a, b
        gc.collect()
        assert gone() is not None  # frozen: not even a full collection visits it
    assert gc.get_freeze_count() == 0
    gc.collect()
    assert gone() is None
    del c


def test_a_callers_frozen_objects_stay_frozen():
    gc.freeze()
    try:
        before = gc.get_freeze_count()
        with frozen_heap() as freeze:
            _Node()
            freeze()
            assert gc.get_freeze_count() == before
        assert gc.get_freeze_count() == before
    finally:
        gc.unfreeze()
