# tests/elements
