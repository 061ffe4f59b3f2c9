"""How the study runs in its process (report/study.py): its frozen heap (objects kept out of the
collector's passes during the study only, a caller's own frozen objects left frozen, garbage made
of frozen objects still collected once the study ends) and BLAS on one thread, given back after."""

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


def test_the_study_runs_blas_on_one_thread_and_gives_the_threads_back(tmp_path, monkeypatch):
    from threadpoolctl import threadpool_info

    import puu_pin
    from puu_pin.report import study
    from puu_pin.report.html import Section

    def blas_threads():
        return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]

    before = blas_threads()
    assert before  # numpy's OpenBLAS is found, else this test would prove nothing
    seen = []

    def probe(ctx):
        seen.append(blas_threads())
        return Section("probe", "<p>probe</p>")

    monkeypatch.setattr(study, "SECTIONS", [("design", probe)])
    study.run_study(puu_pin.Design(), tmp_path, quick=True, progress=False)
    assert seen == [[1] * len(before)]
    assert blas_threads() == before
