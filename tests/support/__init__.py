"""Test support shared by the tests and the benchmarks (library code never imports it)."""
