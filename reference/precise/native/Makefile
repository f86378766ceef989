# The reference's C kernel (arbkernel.c) as the extension module _arbkernel<EXT_SUFFIX> here,
# against Debian's Arb 2.23 (libflint-arb-dev, installed when its header is missing) and the
# interpreter PY (its headers and extension suffix). Optional at run time: without it the
# Python path runs (reference.precise.native). Incremental.

PY      ?= python3
CC      ?= cc
CFLAGS  ?= -O2
WARN    := -Wall -Wextra
EXT     := $(shell $(PY) -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")
PYINC   := $(shell $(PY) -c "import sysconfig; print(sysconfig.get_paths()['include'])")
ARB_H   ?= /usr/include/arb.h
TARGET  := _arbkernel$(EXT)

.PHONY: all clean
all: $(TARGET)

APT := DEBIAN_FRONTEND=noninteractive apt-get -qq -y --no-install-recommends
APT_LOCK ?= flock /tmp/lieverify-apt.lock
$(ARB_H):
	@pkgs=libflint-arb-dev; command -v $(CC) >/dev/null 2>&1 || pkgs="$$pkgs gcc"; \
	if [ "$$(id -u)" = 0 ]; then sudo=; elif command -v sudo >/dev/null 2>&1; then sudo="sudo -n"; \
	else echo "reference kernel: $@ is missing and this user cannot install $$pkgs (need root)"; exit 1; fi; \
	echo "reference kernel: installing $$pkgs"; \
	$$sudo $(APT_LOCK) env $(APT) install $$pkgs >/dev/null 2>&1 || \
	{ $$sudo $(APT_LOCK) apt-get -qq update >/dev/null && $$sudo $(APT_LOCK) env $(APT) install $$pkgs >/dev/null; }; \
	test -f $@ || { echo "reference kernel: $@ still missing after installing $$pkgs"; exit 1; }

$(TARGET): arbkernel.c Makefile | $(ARB_H)
	$(CC) $(CFLAGS) $(WARN) -shared -fPIC -I$(PYINC) -I/usr/include/flint -o $@.tmp arbkernel.c \
	  -lflint-arb -lflint -lgmp -lm
	mv -f $@.tmp $@

clean:
	rm -f $(TARGET)
