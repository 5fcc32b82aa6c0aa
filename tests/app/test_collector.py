"""Cyclic garbage is collected on the GUI thread only (app/collector.py): a collection in a
background job could destroy VTK objects while the GUI thread renders, and freeze the editor."""
import gc
import threading


class _Cycle:
    """An object in a reference cycle that notes the thread its collection ran on."""

    def __init__(self, seen: list):
        self.seen = seen
        self.me = self

    def __del__(self):
        self.seen.append(threading.current_thread().name)


def test_background_threads_leave_cycles_to_the_gui_thread(window, qtbot):
    from app.collector import FULL_EVERY, INTERVAL_MS, collect_on_gui_thread

    collector = collect_on_gui_thread()
    assert not gc.isenabled()
    assert collector.timer.isActive() and collector.timer.interval() == INTERVAL_MS
    assert collector.thread() == window.thread()
    seen: list = []

    def job():
        # thousands of cycles: past generation 0's threshold (700) several times over, so
        # automatic collection would have run in this thread
        for _ in range(5000):
            _Cycle(seen)

    worker = threading.Thread(target=job, name="background job")
    worker.start()
    worker.join()
    assert seen == []                     # nothing was collected in the background thread
    collector.ticks = FULL_EVERY - 1      # the timer's next tick: its full collection, here on the GUI thread
    collector.collect()
    assert len(seen) == 5000
    assert set(seen) == {threading.main_thread().name}
