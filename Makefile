# One entry point per task. `make test` is what CI runs (.ci/run).
PYTHON ?= python3

# `make wheel`: one abi3 wheel (CPython >= 3.10) for manylinux $(MANYLINUX),
# linked by zig (the ziglang package) against that old glibc, so it installs
# on any x86-64 Linux from glibc 2.17 on; SIMD copies are chosen at run time.
WHEEL_DIR := build/wheels
SDIST_DIR := build/sdist
MANYLINUX ?= manylinux_2_17
MATURIN := "maturin>=1.9,<2" "ziglang>=0.17,<0.18"
# maturin runs zig as `python3 -m ziglang`: the python3 of $(PYTHON)'s folder
PYTHON_BIN = $(shell $(PYTHON) -c 'import os, sys; print(os.path.dirname(sys.executable))')

.PHONY: test lint rust-test install wheel sdist pytest stubtest bench docs

test: install lint rust-test pytest stubtest docs

install:
	$(PYTHON) -m pip install --quiet ".[test,docs]"

lint:
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings
	$(PYTHON) -m ruff check python/packfatigue tests benches
	$(PYTHON) -m mypy python/packfatigue

# proptest draws the same cases on every run unless PROPTEST_RNG_SEED is given
rust-test:
	PROPTEST_RNG_SEED=$${PROPTEST_RNG_SEED:-20261214} cargo test --workspace

# maturin checks the manylinux tag itself (symbol versions, linked libraries);
# auditwheel checks it again and must name the same tag
wheel:
	$(PYTHON) -m pip install --quiet $(MATURIN) "auditwheel>=6"
	rm -f $(WHEEL_DIR)/packfatigue-*.whl
	PATH="$(PYTHON_BIN):$$PATH" $(PYTHON) -m maturin build --release --locked --zig \
		--compatibility $(MANYLINUX) --out $(WHEEL_DIR)
	$(PYTHON) -m auditwheel show $(WHEEL_DIR)/packfatigue-*-cp310-abi3-*.whl | tee build/auditwheel.txt
	grep -q '"$(MANYLINUX)_x86_64"' build/auditwheel.txt || \
		{ echo "auditwheel does not find the wheel $(MANYLINUX) compliant"; exit 1; }

# the sdist must hold the Rust workspace and the data files, and its Cargo
# workspace must resolve offline from its Cargo.lock (maturin leaves the
# benches crate out, so cargo prunes its entries: no --locked here)
sdist:
	$(PYTHON) -m pip install --quiet $(MATURIN)
	rm -rf $(SDIST_DIR) && mkdir -p $(SDIST_DIR)/unpacked
	$(PYTHON) -m maturin sdist --out $(SDIST_DIR)
	tar -xzf $(SDIST_DIR)/packfatigue-*.tar.gz -C $(SDIST_DIR)/unpacked
	cd $(SDIST_DIR)/unpacked/packfatigue-* && for f in Cargo.lock rust/packfatigue-core/src/lib.rs \
		rust/packfatigue-py/src/lib.rs python/packfatigue/_core.pyi python/packfatigue/py.typed \
		python/packfatigue/data/default_study.toml; do \
		[ -f "$$f" ] || { echo "the sdist lacks $$f"; exit 1; }; done && \
		cargo metadata --offline --format-version 1 >/dev/null

pytest:
	$(PYTHON) -m pytest -q

stubtest:
	$(PYTHON) -m mypy.stubtest packfatigue._core --ignore-missing-stub

bench:
	$(PYTHON) -m pip install --quiet ".[bench]"
	cargo bench -p packfatigue-benches
	for b in benches/*.py; do echo "== $$b"; $(PYTHON) $$b || exit 1; done

docs:
	$(PYTHON) -m mkdocs build --strict --site-dir build/site
