# Thin wrappers around ./dev (which needs nothing but Python 3.11).
.PHONY: serve test install lint lock bench worker ci
serve:
	./dev serve
test:
	./dev test
install:
	./dev install
lint:
	./dev lint
lock:
	./dev lock
bench:
	./dev bench
worker:
	./dev worker
ci:
	bash .ci/run
