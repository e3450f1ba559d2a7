"""Test sets made by the project (procedural, fixed seeds), for tests, benchmarks and notebooks."""
