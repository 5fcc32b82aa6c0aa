# Human Factory: every set-up step in one place. `make run` opens the editor on the built-in
# actors; `make test` runs the whole test suite (headless, under Xvfb). Both install what they
# need first: Debian packages (when run as root, or with sudo) and a virtual environment.

VENV ?= .venv
PYTHON ?= python3
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

# Qt's xcb platform plugin, OpenGL for VTK, a virtual X server for headless runs; libva for Qt
# Multimedia's FFmpeg backend (sound in playback); espeak-ng speaks the voices of the lip-sync tests
DEBIAN_PACKAGES := xvfb xauth libgl1 libegl1 libgl1-mesa-dri libglx-mesa0 libosmesa6 \
	libxcb-cursor0 libxkbcommon-x11-0 libxkbcommon0 libxcb-icccm4 libxcb-image0 libxcb-keysyms1 \
	libxcb-randr0 libxcb-render-util0 libxcb-shape0 libxcb-xinerama0 libxcb-xkb1 libxcb-xfixes0 \
	libx11-xcb1 libxrender1 libxt6 libxext6 libxi6 libsm6 libice6 libfontconfig1 libfreetype6 \
	libdbus-1-3 libglib2.0-0 fonts-dejavu-core espeak-ng \
	libva2 libva-drm2

.PHONY: run test benchmark system-packages venv screenshot clean

run: system-packages venv
	@if [ -n "$$DISPLAY" ] || [ -n "$$WAYLAND_DISPLAY" ]; then $(PY) -m app; \
	else echo "no display here: the editor runs on a virtual screen (use 'make screenshot' to see it)"; \
		xvfb-run -a -s "-screen 0 1600x1000x24" $(PY) -m app; fi

test: system-packages venv
	$(VENV)/bin/ruff check --select F,E9 facecore app benchmarks tests
	$(VENV)/bin/lint-imports
	xvfb-run -a -s "-screen 0 1600x1000x24" $(PY) -m pytest

benchmark: system-packages venv
	xvfb-run -a -s "-screen 0 1600x1000x24" $(PY) -m benchmarks

screenshot: system-packages venv
	xvfb-run -a -s "-screen 0 1600x1000x24" $(PY) -m app --screenshot humanfactory.png

system-packages:
	@missing=$$(for p in $(DEBIAN_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
		if [ "$$(id -u)" = 0 ]; then SUDO=; elif command -v sudo >/dev/null; then SUDO=sudo; \
		else echo "please install: $$missing" >&2; exit 1; fi; \
		echo "installing Debian packages: $$missing"; \
		$$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	fi

venv: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[app,test]'
	touch $(STAMP)

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .hypothesis
