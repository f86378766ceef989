# The JavaScript drivers (driver.mjs), one Node script serving two targets, into ../build/:
#   gl-matrix  gl-matrix 3.4.4 (float32 with its default Float32Array, float64 with
#              glMatrix.setMatrixArrayType(Float64Array))
#   three      three.js 0.188.0 (float64)
# The packages are pinned by package-lock.json and installed into node_modules by `npm ci`
# (from the npm registry on the first build, again only when package.json or the lock file
# change). Each target gets a launcher ../build/<name>, a shell script that execs the node found
# here on driver.mjs (found relative to the launcher, so the checkout may move), and its node,
# V8 and package versions in ../build/<name>.json (from `driver.mjs <name> --build-info`) for the
# report. Without node and npm this installs Debian's nodejs and npm when run as root (or through
# sudo); otherwise it prints why and builds nothing, and the drivers' tests skip saying so.

BUILD   := ../build
NODE    ?= $(shell command -v node 2>/dev/null)
NPM     ?= $(shell command -v npm 2>/dev/null)
NAMES   := gl-matrix three
STAMP   := node_modules/.package-lock.json
OUTPUTS := $(foreach n,$(NAMES),$(BUILD)/$(n) $(BUILD)/$(n).json)
APT     := DEBIAN_FRONTEND=noninteractive apt-get -qq -y --no-install-recommends
# apt and dpkg take one lock: driver builds that run side by side take their turns here
APT_LOCK ?= flock /tmp/lieverify-apt.lock

.PHONY: all clean
ifeq ($(and $(NODE),$(NPM)),)
# Debian's packages, installed quietly as root (or through sudo) when missing; then make again.
all:
	@if [ "$$(id -u)" = 0 ]; then sudo=; elif command -v sudo >/dev/null 2>&1; then sudo="sudo -n"; \
	else echo "js drivers: node/npm not found and this user cannot install them (need root); not built."; exit 0; fi; \
	echo "js drivers: installing nodejs npm"; \
	{ $$sudo $(APT_LOCK) env $(APT) install nodejs npm >/dev/null 2>&1 || \
	  { $$sudo $(APT_LOCK) apt-get -qq update >/dev/null && $$sudo $(APT_LOCK) env $(APT) install nodejs npm >/dev/null; }; } && \
	command -v node >/dev/null && command -v npm >/dev/null && $(MAKE) --no-print-directory all || \
	echo "js drivers: could not install nodejs and npm; not built."
else
all: $(OUTPUTS)

$(STAMP): package.json package-lock.json
	$(NPM) ci --no-audit --no-fund --ignore-scripts --loglevel=error
	@touch $@

$(BUILD):
	mkdir -p $@

$(BUILD)/%: driver.mjs Makefile $(STAMP) | $(BUILD)
	@printf '%s\n' '#!/bin/sh' \
	  '# lieverify $* driver (written by verify/drivers/js/Makefile)' \
	  'here=$$(cd "$$(dirname "$$0")" && pwd)' \
	  'exec $(NODE) "$$here/../js/driver.mjs" $* "$$@"' > $@.tmp
	@chmod +x $@.tmp
	mv -f $@.tmp $@

$(BUILD)/%.json: $(BUILD)/% $(STAMP)
	$< --build-info > $@.tmp
	mv -f $@.tmp $@
endif

clean:
	rm -f $(OUTPUTS)
