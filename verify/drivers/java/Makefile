# The Java driver (src/main/java/org/lieverify/driver/Driver.java, Geometry.java) for Apache
# Commons Math and Apache Commons Geometry, into ../build/:
#   commons-math      org.apache.commons:commons-math3 at the version pom.xml pins (float64)
#   commons-geometry  org.apache.commons:commons-geometry-euclidean at the version pom.xml pins
#                     (float64); the same jar, run with --target commons-geometry
# Built by Maven (`mvn -q -B package`; every plugin version is pinned in pom.xml too): the
# first build downloads the library and the plugins from Maven Central into the local Maven
# repository (~/.m2); later builds run offline (`mvn -o`) and go online again only when that
# fails (a pin changed). target/commons-math-driver.jar names the libraries' jars in
# target/lib/ in its manifest Class-Path. The launchers ../build/commons-math and
# ../build/commons-geometry are shell scripts that exec the java found here on that jar (found
# relative to the launcher, so the checkout may move); ../build/<target>.json holds the JVM's
# and the library's versions (from `--build-info`) for the report. The JVM runs with its default compilers (-XX:+UseSerialGC only: one GC
# thread for a single-threaded driver; Java's double arithmetic is IEEE-strict whichever
# compiler runs it). Incremental: nothing is rebuilt, and mvn is not even run, when nothing
# changed. Without java and mvn this installs Debian's openjdk-17-jdk-headless and maven when
# run as root (or through sudo); otherwise it prints why and builds nothing, and the driver's
# tests skip saying so.

BUILD   := ../build
JAVA    ?= $(shell command -v java 2>/dev/null)
MVN     ?= $(shell command -v mvn 2>/dev/null)
SOURCES := pom.xml Makefile $(shell find src -name '*.java' 2>/dev/null)
JAR     := target/commons-math-driver.jar
OUTPUTS := $(BUILD)/commons-math $(BUILD)/commons-math.json \
           $(BUILD)/commons-geometry $(BUILD)/commons-geometry.json
APTGET  ?= apt-get
APT     := DEBIAN_FRONTEND=noninteractive $(APTGET) -qq -y --no-install-recommends
# apt and dpkg take one lock: driver builds that run side by side take their turns here
APT_LOCK ?= flock /tmp/lieverify-apt.lock
MVNOPTS := -q -B -Dstyle.color=never
JVMOPTS := -XX:+UseSerialGC -Xshare:auto

.PHONY: all clean
ifeq ($(and $(JAVA),$(MVN)),)
# Debian's packages, installed quietly as root (or through sudo) when missing; then make again
# with the java and mvn found.
all:
	@if [ "$$(id -u)" = 0 ]; then sudo=; elif command -v sudo >/dev/null 2>&1; then sudo="sudo -n"; \
	else echo "java driver: java/mvn not found and this user cannot install them (need root); not built."; exit 0; fi; \
	echo "java driver: java/mvn not found (JAVA='$(JAVA)' MVN='$(MVN)'); installing openjdk-17-jdk-headless maven"; \
	{ $$sudo $(APT_LOCK) env $(APT) install openjdk-17-jdk-headless maven >/dev/null 2>&1 || \
	  { $$sudo $(APT_LOCK) $(APTGET) -qq update >/dev/null 2>&1 && $$sudo $(APT_LOCK) env $(APT) install openjdk-17-jdk-headless maven >/dev/null 2>&1; }; } && \
	java=$$(command -v java) && mvn=$$(command -v mvn) && \
	$(MAKE) --no-print-directory all JAVA="$$java" MVN="$$mvn" || \
	echo "java driver: could not install java and maven; not built."
else
all: $(OUTPUTS)

$(JAR): $(SOURCES)
	$(MVN) $(MVNOPTS) -o package >/dev/null 2>&1 || $(MVN) $(MVNOPTS) package
	@touch $@

$(BUILD):
	mkdir -p $@

$(BUILD)/commons-math: $(JAR) | $(BUILD)
	@printf '%s\n' '#!/bin/sh' \
	  '# lieverify commons-math driver (written by verify/drivers/java/Makefile)' \
	  'here=$$(cd "$$(dirname "$$0")" && pwd)' \
	  'exec $(JAVA) $(JVMOPTS) -jar "$$here/../java/$(JAR)" "$$@"' > $@.tmp
	@chmod +x $@.tmp
	mv -f $@.tmp $@

$(BUILD)/commons-geometry: $(JAR) | $(BUILD)
	@printf '%s\n' '#!/bin/sh' \
	  '# lieverify commons-geometry driver (written by verify/drivers/java/Makefile)' \
	  'here=$$(cd "$$(dirname "$$0")" && pwd)' \
	  'exec $(JAVA) $(JVMOPTS) -jar "$$here/../java/$(JAR)" --target commons-geometry "$$@"' > $@.tmp
	@chmod +x $@.tmp
	mv -f $@.tmp $@

$(BUILD)/%.json: $(BUILD)/%
	$< --build-info > $@.tmp
	mv -f $@.tmp $@
endif

clean:
	rm -f $(OUTPUTS)
	rm -rf target
