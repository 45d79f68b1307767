# Thin wrappers around ./dev (which needs nothing but Python 3.11).
.PHONY: serve test install bench worker ci
serve:
	./dev serve
test:
	./dev test
install:
	./dev install
bench:
	./dev bench
worker:
	./dev worker
ci:
	bash .ci/run
