"""``humanfactory [FILE] [--screenshot OUT.png [--workspace sculpt|morph|animate]]`` or
``python -m app``."""
from __future__ import annotations

import argparse
import logging
import sys
import time


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="humanfactory", description="Human Factory: design, transform and "
                                     "animate 3D human faces.")
    parser.add_argument("file", nargs="?", help="a project (.hfp) or a mesh to open (default: the built-in actors)")
    parser.add_argument("--screenshot", metavar="OUT.png",
                        help="open the window, wait until the face is rendered, save a screenshot and exit")
    parser.add_argument("--workspace", choices=("sculpt", "morph", "animate"), default="sculpt",
                        help="the workspace to open: morph prepares the built-ins at 50%% with the strip view, "
                             "animate plays a demo script")
    parser.add_argument("--verbose", action="store_true")
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(message)s")
    started = time.perf_counter()
    from PySide6 import QtCore, QtWidgets

    from .demo import show_demo
    from .mainwindow import QtMainWindow

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(sys.argv[:1])
    app.setApplicationName("Human Factory")
    app.setOrganizationName("HumanFactory")
    window = QtMainWindow()
    # the window first: its 3D view imports pyvista (most of the start-up) when the face is shown
    window.show()
    app.processEvents()
    log = logging.getLogger(__name__)
    log.info("window shown after %.2f s", time.perf_counter() - started)
    window.new_project()
    if not args.screenshot and not args.file:   # a file to open wins; the offer waits for the next start
        from .autosave import offer_recovery

        offer_recovery(window)   # after a crash: the autosaved work, with when it was saved
    if args.file:
        window.open_file(args.file, wait=bool(args.screenshot))
    if args.workspace != "sculpt":
        show_demo(window, args.workspace)
    app.processEvents()
    log.info("interactive after %.2f s (the face shown)", time.perf_counter() - started)
    if args.screenshot:
        status = {"code": 1}

        def shoot():
            ok = window.save_window_screenshot(args.screenshot)
            status["code"] = 0 if ok else 1
            window.document.undo_stack.setClean()
            window.close()
            app.quit()

        QtCore.QTimer.singleShot(300, shoot)
        app.exec()
        return status["code"]
    return app.exec()


if __name__ == "__main__":
    sys.exit(main())
