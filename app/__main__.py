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
    from .startup import QtStartup

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(sys.argv[:1])
    app.setApplicationName("Human Factory")
    app.setOrganizationName("HumanFactory")
    window = QtMainWindow()
    window.show()
    status = {"code": 0}

    def then(window):
        """Once the built-ins are shown: what the command line asked for."""
        if not args.screenshot and not args.file:   # a file to open wins; the offer waits for the next start
            from .autosave import offer_recovery

            offer_recovery(window)   # after a crash: the autosaved work, with when it was saved
        if args.file:
            window.open_file(args.file, wait=bool(args.screenshot), ask=not args.screenshot)
        if args.workspace != "sculpt":
            show_demo(window, args.workspace)
        if args.screenshot:
            status["code"] = 1
            QtCore.QTimer.singleShot(300, shoot)

    def shoot():
        ok = window.save_window_screenshot(args.screenshot)
        status["code"] = 0 if ok else 1
        window.document.undo_stack.setClean()
        window.close()
        app.quit()

    # the window answers input from here on; the 3D view's modules and the face load behind it
    startup = QtStartup(window, started, then)   # noqa: F841  (kept until the event loop ends)
    code = app.exec()
    return status["code"] if args.screenshot else code


if __name__ == "__main__":
    sys.exit(main())
