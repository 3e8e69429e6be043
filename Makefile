# Thin wrapper over ./dev.sh (which works without make on a fresh machine).
.PHONY: setup run test openapi bench
setup run test openapi bench:
	./dev.sh $@
