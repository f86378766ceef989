# The exemplary's C kernel (exemplarykernel.c: SO(3) and S³ Exp) as the extension module
# _exemplarykernel<EXT_SUFFIX> here, for the interpreter PY (its headers and extension suffix).
# No library beyond libm. -ffp-contract=off: no product and sum may be fused, so every step
# rounds as numpy's does (-fno-math-errno only lets √ be one instruction). Optional at run time: without it numpy's path runs
# (verify.exemplary.native). Incremental.

PY      ?= python3
CC      ?= cc
CFLAGS  ?= -O3
WARN    := -Wall -Wextra
EXT     := $(shell $(PY) -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")
PYINC   := $(shell $(PY) -c "import sysconfig; print(sysconfig.get_paths()['include'])")
TARGET  := _exemplarykernel$(EXT)

.PHONY: all clean
all: $(TARGET)

$(TARGET): exemplarykernel.c exemplary_t.h exemplary_levels.h Makefile
	$(CC) $(CFLAGS) -ffp-contract=off -fno-math-errno -fno-trapping-math $(WARN) -shared -fPIC -I$(PYINC) \
	  -o $@.tmp exemplarykernel.c -lm
	mv -f $@.tmp $@

clean:
	rm -f $(TARGET)
