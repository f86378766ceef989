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

# Debian's packages, installed quietly as root (or through sudo) when missing; apt and dpkg
# take one lock, so builds that run side by side take their turns (verify/drivers/apt-install.sh).
APT_LOCK ?= flock /tmp/lieverify-apt.lock
$(ARB_H):
	@APT_LOCK='$(APT_LOCK)' sh ../../../verify/drivers/apt-install.sh "reference kernel" $@ $(CC) gcc libflint-arb-dev

$(TARGET): arbkernel.c Makefile | $(ARB_H)
	$(CC) $(CFLAGS) $(WARN) -shared -fPIC -I$(PYINC) -I/usr/include/flint -o $@.tmp arbkernel.c \
	  -lflint-arb -lflint -lgmp -lm
	mv -f $@.tmp $@

clean:
	rm -f $(TARGET)
